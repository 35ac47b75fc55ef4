// The stroke pass: each fragment of a stroke's ribbon put in one of its pixel's STROKE_SLOTS
// slots (an A-buffer of fixed depth: a count per pixel, taken by a per-pixel atomic, and the
// slots (view depth, premultiplied RGBA as halves) in a buffer), which the ray caster merges
// into the ray at each fragment's depth (raycast.frag, STROKES). Every
// brick draws the same triangles; a fragment is kept by the brick that owns its point on the
// pixel's ray (common.glsl's ray and ownership test, the samples' own), so each is drawn once,
// inside its brick's k-d cell. Nothing is written to the colour buffer. The pencil texture is
// grain per frame pixel, the same whichever brick draws it.
layout(early_fragment_tests) in;
layout(r32ui, binding = 1) uniform coherent uimage2D strokeHeads;  // fragments a pixel got
layout(std430, binding = 2) writeonly buffer StrokeNodes { uvec4 strokeNodes[]; };
uniform int pencil;
uniform int strokeRowLength;  // pixels a row of the brick's rectangle
in float vDepth;
in vec4 vRgba;
in float vAcross;

float hash(vec2 p) {
    return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453);
}

void main() {
    vec3 base, dir;
    rayOf(fragmentNdc(), base, dir);
    if (!owned(base + vDepth * dir)) return;
    vec4 c = vRgba;
    // A soft edge across the ribbon.
    c *= clamp(2.0 - 2.0 * abs(vAcross), 0.0, 1.0);
    if (pencil != 0) {
        vec2 pixel = floor(framePixelCentre());
        c *= 0.45 + 0.55 * hash(pixel);
    }
    if (c.a < 1.0 / 512.0) return;
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uint slot = imageAtomicAdd(strokeHeads, pixel, 1u);
    if (slot >= uint(STROKE_SLOTS)) return;  // counted: the ray caster sees the pixel overflowed
    uint at = (uint(pixel.y) * uint(strokeRowLength) + uint(pixel.x)) * uint(STROKE_SLOTS) + slot;
    strokeNodes[at] = uvec4(floatBitsToUint(vDepth), packHalf2x16(c.rg), packHalf2x16(c.ba), 0u);
}
