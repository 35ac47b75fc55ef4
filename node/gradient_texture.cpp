// Building the gradient texture with a compute shader (see gradient_texture.h).
#include "node/gradient_texture.h"

#include <GL/glext.h>

#include <algorithm>
#include <cmath>

#include "node/program_cache.h"
#include "node/shader_sources.h"
#include "src/log.h"

namespace kdswap::node {

GradientSteps gradientSteps(const ResampledBrick& brick, glm::dvec3 spacing) {
    GradientSteps s;
    double bound = 0.0;
    for (int a = 0; a < 3; ++a) {
        const int n = brick.dims[a];
        if (n < 2) continue;
        // Voxels per texel; a difference reaches one voxel, or one texel where that is larger.
        const double voxels = (brick.indexDomain.hi[a] - brick.indexDomain.lo[a]) / (n - 1);
        if (!(voxels > 0.0)) continue;
        s.stepTexels[a] = std::max(1.0, 1.0 / voxels);
        s.invTwoStep[a] = 0.5 / (s.stepTexels[a] * voxels * spacing[a]);
        bound = std::max(bound, std::abs(s.invTwoStep[a]));
    }
    // Every finite component is at most (max − min)·|1/(2·step)|: brought to 2^15 (below the
    // half float's 65504).
    bound *= double(brick.maxValue) - double(brick.minValue);
    if (bound > 0.0 && std::isfinite(bound))
        s.scale = static_cast<float>(std::exp2(std::ceil(std::log2(bound)) - 15.0));
    return s;
}

GradientTexture::GradientTexture()
    : program_(linkComputeProgram(shaders::gradient_comp, "gradient")) {}

GradientTexture::~GradientTexture() {
    glDeleteTextures(1, &texture_);
    glDeleteProgram(program_);
}

void GradientTexture::build(GLuint volumeTexture, glm::ivec3 dims, const GradientSteps& steps) {
    // Immutable storage: a new texture per brick.
    glDeleteTextures(1, &texture_);
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_3D, texture_);
    glTexStorage3D(GL_TEXTURE_3D, 1, GL_RGBA16F, dims.x, dims.y, dims.z);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
    dims_ = dims;
    scale_ = steps.scale;

    glUseProgram(program_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, volumeTexture);
    glBindImageTexture(0, texture_, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glUniform3i(glGetUniformLocation(program_, "dims"), dims.x, dims.y, dims.z);
    const glm::vec3 reach(steps.stepTexels), inv(steps.invTwoStep);
    glUniform3f(glGetUniformLocation(program_, "stepTexels"), reach.x, reach.y, reach.z);
    glUniform3f(glGetUniformLocation(program_, "invTwoStep"), inv.x, inv.y, inv.z);
    glUniform1f(glGetUniformLocation(program_, "invScale"), 1.0f / steps.scale);
    glDispatchCompute((dims.x + 7) / 8, (dims.y + 7) / 8, dims.z);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    glBindImageTexture(0, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glUseProgram(0);
    const GLenum e = glGetError();
    if (e == GL_OUT_OF_MEMORY) throw Error("OpenGL: out of memory in the gradient texture");
    if (e != GL_NO_ERROR)
        throw Error(fmt("OpenGL: error 0x", std::hex, e, " in the gradient texture"));
}

std::vector<glm::vec4> GradientTexture::read() const {
    std::vector<glm::vec4> texels(static_cast<std::size_t>(dims_.x) * dims_.y * dims_.z);
    glBindTexture(GL_TEXTURE_3D, texture_);
    glGetTexImage(GL_TEXTURE_3D, 0, GL_RGBA, GL_FLOAT, texels.data());
    for (glm::vec4& t : texels) t = glm::vec4(glm::vec3(t) * scale_, t.w);
    return texels;
}

}  // namespace kdswap::node
