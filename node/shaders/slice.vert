// Slice triangles: clip-space positions in the brick's rectangle, and per slice (flat) the
// plane's view depth and the affine map from image-plane ndc to index coordinates on it.
layout(location = 0) in vec2 position;
layout(location = 1) in float depth;
layout(location = 2) in vec3 base;
layout(location = 3) in vec3 dx;
layout(location = 4) in vec3 dy;
flat out float vDepth;
flat out vec3 vBase;
flat out vec3 vDx;
flat out vec3 vDy;
void main() {
    vDepth = depth;
    vBase = base;
    vDx = dx;
    vDy = dy;
    gl_Position = vec4(position, 0.0, 1.0);
}
