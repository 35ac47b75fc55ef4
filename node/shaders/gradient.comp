// The brick's gradient texture (node/gradient_texture.h): one invocation per texel, central
// differences along each axis of the brick's volume texture, reaching `stepTexels` either way
// (linear between texels where that is not a whole number of texels), clamped at the edges as
// GL_CLAMP_TO_EDGE samples the volume. Stores (g·invScale, 1), or 0 where a difference is not
// finite. Prepended with "#version 450 core".

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(binding = 0) uniform sampler3D volume;  // texelFetch only
layout(rgba16f, binding = 0) uniform writeonly image3D gradient;
uniform ivec3 dims;
uniform vec3 stepTexels;  // ≥ 1
uniform vec3 invTwoStep;  // 1/(2·step) in world units per axis; 0 on an axis of one texel
uniform float invScale;

// NaN/Inf test on the bits (immune to fast-math folding of isnan).
bool finite(float v) { return (floatBitsToUint(v) & 0x7f800000u) != 0x7f800000u; }

float at(ivec3 p) { return texelFetch(volume, clamp(p, ivec3(0), dims - 1), 0).r; }

// The brick at p + s along axis a, linear between texels (a NaN end stays NaN).
float along(ivec3 p, int a, float s) {
    float i = floor(s), f = s - i;
    ivec3 e = ivec3(0);
    e[a] = int(i);
    float lo = at(p + e);
    if (f == 0.0) return lo;
    e[a] += 1;
    return lo + f * (at(p + e) - lo);
}

void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(p, dims))) return;
    vec4 g = vec4(0.0, 0.0, 0.0, 1.0);
    for (int a = 0; a < 3; ++a) {
        float d = along(p, a, stepTexels[a]) - along(p, a, -stepTexels[a]);
        if (!finite(d)) {
            g = vec4(0.0);
            break;
        }
        g[a] = d * invTwoStep[a] * invScale;
    }
    imageStore(gradient, p, g);
}
