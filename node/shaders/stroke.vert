// A stroke's ribbon (src/flow/stroke_geometry.h): clip positions with w = view depth in
// perspective, so the view depth and the colour interpolate perspective-correctly.
layout(location = 0) in vec4 position;
layout(location = 1) in float depth;
layout(location = 2) in vec4 rgba;
layout(location = 3) in float across;
out float vDepth;
out vec4 vRgba;
out float vAcross;
void main() {
    vDepth = depth;
    vRgba = rgba;
    vAcross = across;
    gl_Position = position;
}
