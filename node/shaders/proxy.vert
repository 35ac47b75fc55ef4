// Proxy geometry of the occupied blocks: clip-space positions with w = view depth
// (perspective) or 1 (orthographic), so the view depth t interpolates perspective-correctly to
// the depth at which the pixel's ray meets the face.
layout(location = 0) in vec4 position;
layout(location = 1) in float depth;
out float vDepth;
void main() {
    vDepth = depth;
    gl_Position = position;
}
