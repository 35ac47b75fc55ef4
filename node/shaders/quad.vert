// The brick's rectangle (or its proxy geometry) in clip space: the fragment shader recomputes
// everything from the pixel.
layout(location = 0) in vec2 position;
void main() { gl_Position = vec4(position, 0.0, 1.0); }
