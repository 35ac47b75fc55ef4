// The brick renderer's GL objects and the state of its brick (see renderer_state.h).
#include "node/renderer_state.h"

#include <algorithm>
#include <cstddef>

#include "node/gl_helpers.h"
#include "node/slicing.h"
#include "src/log.h"

namespace kdswap::node {

VolumeRenderer::Impl::Impl() {
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxRenderbuffer);
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3dTexture);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, maxViewport);

    glGenVertexArrays(1, &sliceVao);
    glBindVertexArray(sliceVao);
    glGenBuffers(1, &sliceVbo);
    glBindBuffer(GL_ARRAY_BUFFER, sliceVbo);
    const GLsizei stride = sizeof(SliceVertex);
    const auto attrib = [&](GLuint i, GLint n, std::size_t offset) {
        glEnableVertexAttribArray(i);
        glVertexAttribPointer(i, n, GL_FLOAT, GL_FALSE, stride, bufferOffset(offset));
    };
    attrib(0, 2, offsetof(SliceVertex, position));
    attrib(1, 1, offsetof(SliceVertex, depth));
    attrib(2, 3, offsetof(SliceVertex, base));
    attrib(3, 3, offsetof(SliceVertex, dx));
    attrib(4, 3, offsetof(SliceVertex, dy));

    // The whole viewport as two triangles.
    glGenVertexArrays(1, &quadVao);
    glBindVertexArray(quadVao);
    glGenBuffers(1, &quadVbo);
    glBindBuffer(GL_ARRAY_BUFFER, quadVbo);
    const float quad[12] = {-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);

    // Trilinear, clamp to edge: the texture covers the owned region plus its margin.
    glGenTextures(1, &volumeTexture);
    glBindTexture(GL_TEXTURE_3D, volumeTexture);
    textureParameters(GL_TEXTURE_3D, GL_LINEAR);
    glGenTextures(1, &preintHalfTexture);
    glBindTexture(GL_TEXTURE_2D, preintHalfTexture);
    textureParameters(GL_TEXTURE_2D, GL_LINEAR);
    glGenTextures(1, &preintTexture);
    glBindTexture(GL_TEXTURE_2D, preintTexture);
    textureParameters(GL_TEXTURE_2D, GL_LINEAR);
    glGenTextures(1, &occupancyTexture);
    glBindTexture(GL_TEXTURE_3D, occupancyTexture);
    textureParameters(GL_TEXTURE_3D, GL_NEAREST);
    glGenTextures(1, &cellRangeTexture);
    glBindTexture(GL_TEXTURE_3D, cellRangeTexture);
    textureParameters(GL_TEXTURE_3D, GL_NEAREST);
    glGenBuffers(1, &counterBuffer);
    glBindBuffer(GL_ATOMIC_COUNTER_BUFFER, counterBuffer);
    const GLuint zero = 0;
    glBufferData(GL_ATOMIC_COUNTER_BUFFER, sizeof zero, &zero, GL_DYNAMIC_READ);

    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &colorBuffer);
    glGenRenderbuffers(1, &depthBuffer);
    glGenTextures(1, &frontTexture);
    glBindTexture(GL_TEXTURE_2D, frontTexture);
    textureParameters(GL_TEXTURE_2D, GL_NEAREST);
    glGenFramebuffers(1, &proxyFbo);
    glGenTextures(1, &enterTexture);
    glGenTextures(1, &leaveTexture);
    for (GLuint t : {enterTexture, leaveTexture}) {
        glBindTexture(GL_TEXTURE_2D, t);
        textureParameters(GL_TEXTURE_2D, GL_NEAREST);
    }
    glGenVertexArrays(1, &proxyVao);
    glBindVertexArray(proxyVao);
    glGenBuffers(1, &proxyVbo);
    glBindBuffer(GL_ARRAY_BUFFER, proxyVbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(ProxyVertex),
                          bufferOffset(offsetof(ProxyVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, sizeof(ProxyVertex),
                          bufferOffset(offsetof(ProxyVertex, depth)));
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    checkGl("renderer setup");
}

VolumeRenderer::Impl::~Impl() {
    context.makeCurrent();
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &colorBuffer);
    glDeleteRenderbuffers(1, &depthBuffer);
    glDeleteFramebuffers(1, &proxyFbo);
    glDeleteTextures(1, &enterTexture);
    glDeleteTextures(1, &leaveTexture);
    glDeleteTextures(1, &frontTexture);
    glDeleteBuffers(1, &proxyVbo);
    glDeleteVertexArrays(1, &proxyVao);
    const GLuint textures[] = {volumeTexture, preintTexture, occupancyTexture, cellRangeTexture};
    glDeleteTextures(4, textures);
    glDeleteTextures(1, &preintHalfTexture);
    glDeleteBuffers(1, &counterBuffer);
    glDeleteBuffers(1, &sliceVbo);
    glDeleteBuffers(1, &quadVbo);
    glDeleteVertexArrays(1, &sliceVao);
    glDeleteVertexArrays(1, &quadVao);
}

// `box` (index space) grown by one ray step each way, within the owned region: segments and
// isosurface crossings reach a step beyond their sample.
Box3d VolumeRenderer::Impl::grownByAStep(const Box3d& box, const CameraFrame& camera,
                                         double sampleDistance) const {
    const double maxStepScale = camera.orthographic ? 1.0 : camera.stepScale(glm::dvec2(1.0, 1.0));
    const glm::dvec3 reach = sampleDistance * maxStepScale / glm::abs(index.spacing);
    return {glm::max(box.lo - reach - 1.0, ownedIndex.lo),
            glm::min(box.hi + reach + 1.0, ownedIndex.hi)};
}

// An image of W×H pixels must fit the renderbuffer and the viewport.
void VolumeRenderer::Impl::checkImageSize(int W, int H) const {
    const int maxSize = std::min({maxRenderbuffer, maxViewport[0], maxViewport[1]});
    if (W < 1 || H < 1 || W > maxSize || H > maxSize)
        throw Error(fmt("image size ", W, "x", H, ": expected 1 to ", maxSize,
                        " pixels per side (GL_MAX_RENDERBUFFER_SIZE)"));
}

// Grows the renderbuffers to hold w×h (they are reused across frames).
void VolumeRenderer::Impl::ensureFramebuffer(int w, int h, bool withDepth) {
    if (w <= fboWidth && h <= fboHeight && (!withDepth || fboHasDepth)) return;
    fboWidth = std::max(fboWidth, w);
    fboHeight = std::max(fboHeight, h);
    fboHasDepth = fboHasDepth || withDepth;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glBindRenderbuffer(GL_RENDERBUFFER, colorBuffer);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, fboWidth, fboHeight);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colorBuffer);
    if (fboHasDepth) {
        glBindRenderbuffer(GL_RENDERBUFFER, depthBuffer);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, fboWidth, fboHeight);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                                  depthBuffer);
    }
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error(fmt("OSMesa: cannot make a ", fboWidth, "x", fboHeight, " float framebuffer"));
    // The proxy pass's two depth targets, sampled by the ray-casting pass.
    glBindFramebuffer(GL_FRAMEBUFFER, proxyFbo);
    GLenum attachment = GL_COLOR_ATTACHMENT0;
    for (GLuint t : {enterTexture, leaveTexture}) {
        glBindTexture(GL_TEXTURE_2D, t);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, fboWidth, fboHeight, 0, GL_RED, GL_FLOAT, nullptr);
        glFramebufferTexture2D(GL_FRAMEBUFFER, attachment++, GL_TEXTURE_2D, t, 0);
    }
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error(fmt("OSMesa: cannot make a ", fboWidth, "x", fboHeight, " proxy framebuffer"));
    checkGl("framebuffer");
}

void VolumeRenderer::Impl::bindTextures() {
    const std::pair<int, std::pair<GLenum, GLuint>> units[] = {
        {kPreintUnit, {GL_TEXTURE_2D, preintTexture}},
        {kPreintHalfUnit, {GL_TEXTURE_2D, preintHalfTexture}},
        {kOccupancyUnit, {GL_TEXTURE_3D, occupancyTexture}},
        {kCellRangeUnit, {GL_TEXTURE_3D, cellRangeTexture}}};
    for (const auto& [unit, tex] : units) {
        glActiveTexture(GL_TEXTURE0 + unit);
        glBindTexture(tex.first, tex.second);
    }
    glActiveTexture(GL_TEXTURE0);
    layers.bind(kLayerUnit);
}

}  // namespace kdswap::node
