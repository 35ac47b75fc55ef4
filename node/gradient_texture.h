// The brick's gradient as a GL_RGBA16F 3D texture, built on the GPU from the brick's volume
// texture by a compute shader (node/shaders/gradient.comp) on the first frame whose style needs
// it, so that a shaded sample takes one trilinear fetch instead of six.
//
// Texel p holds the central differences of the brick along each axis, in data units per world
// unit, reaching one voxel of the volume either way (one texel where a texel is larger, on a
// brick resampled down) and linear between texels, clamped at the edges as GL_CLAMP_TO_EDGE
// samples the volume. For a step of one texel, trilinear filtering of these texels is exactly
// the central difference of the trilinearly filtered brick (the filter's weights shift by one
// texel with the point), and close to it for longer steps. Components are stored divided by a
// power of two, scale(), that brings the largest possible one to 2^15: every gradient above
// 2^-29 of that stays a normal half float, with 11 significant bits. w is 1 where every
// difference is finite and 0 (with a zero gradient) where one is not: a filtered w below 1
// marks a point near a non-finite value, which gets no gradient.
//
// 256³ texels take 128 MiB beside the volume texture's 64 MiB. Needs a current GL context.
#pragma once

#include <GL/gl.h>

#include <glm/glm.hpp>
#include <vector>

#include "src/resample.h"

namespace kdswap::node {

// The differences' reach and units for a brick (GL-free).
struct GradientSteps {
    glm::dvec3 stepTexels{1.0};  // reach either way, in texels (≥ 1)
    glm::dvec3 invTwoStep{0.0};  // 1/(2·reach) in world units, signed as the spacing; 0 on an
                                 // axis of one texel
    float scale = 1.0f;          // stored component = gradient / scale
};

// `spacing`: the volume's world spacing per index axis.
GradientSteps gradientSteps(const ResampledBrick& brick, glm::dvec3 spacing);

class GradientTexture {
  public:
    GradientTexture();  // compiles the compute program
    ~GradientTexture();
    GradientTexture(const GradientTexture&) = delete;
    GradientTexture& operator=(const GradientTexture&) = delete;

    // (Re)builds the texture for a brick of `dims` texels whose R32F volume texture is
    // `volumeTexture`. Leaves texture unit 0 bound to the volume texture.
    void build(GLuint volumeTexture, glm::ivec3 dims, const GradientSteps& steps);

    GLuint id() const { return texture_; }
    float scale() const { return scale_; }
    // The texels read back, decoded (xyz · scale, w), x fastest: for tests.
    std::vector<glm::vec4> read() const;

  private:
    GLuint program_ = 0, texture_ = 0;
    glm::ivec3 dims_{0};
    float scale_ = 1.0f;
};

}  // namespace kdswap::node
