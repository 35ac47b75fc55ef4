// The brick renderer: a GL_R32F 3D texture of the brick, a 1024-entry RGBA32F transfer
// function texture, and one draw call of view-aligned slice triangles, back to front, into a
// float framebuffer object the size of the brick's screen rectangle. The fragment shader
// recomputes the sample point q = base + ndc.x·dx + ndc.y·dy from the pixel centre, with
// per-plane coefficients that do not depend on the brick, so neighbouring bricks test the
// same float q against the same shared face and every sample is drawn exactly once.
#include "node/volume_renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "node/osmesa_context.h"
#include "node/slicing.h"
#include "src/log.h"

namespace kdswap::node {

void setRenderThreads(int threads) {
    if (threads < 1 || std::getenv("LP_NUM_THREADS")) return;
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);
}

namespace {

const char* kVertexShader = R"(#version 450 core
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
)";

// Per-fragment work is the sample point, the ownership test, two texture lookups and the
// opacity correction; everything per frame or per plane is precomputed on the CPU.
const char* kFragmentShader = R"(#version 450 core
flat in float vDepth;
flat in vec3 vBase;
flat in vec3 vDx;
flat in vec3 vDy;
layout(location = 0) out vec4 outColor;
layout(location = 1) out float outDepth;
uniform sampler3D volume;
uniform sampler1D transfer;
uniform vec2 pixelOrigin;   // (x0, y1) of the rectangle in frame pixels, y down
uniform vec2 ndcScale;      // (2/W, 2/H)
uniform vec3 ownedLo;       // owned index region: lo ≤ q < hiTest per axis
uniform vec3 ownedHiTest;   // hi, or the next float above hi where the face is closed
uniform vec3 texScale;      // tex = q·texScale + texOffset
uniform vec3 texOffset;
uniform vec2 tfMap;         // lookup coordinate v·tfMap.x + tfMap.y
uniform float alphaExponent;  // Δs/u
uniform vec2 lateralScale;  // (hw, hh) for perspective, 0 for orthographic
uniform float depthThreshold;
void main() {
    // pixelNdc of the frame pixel: (px + ½) = x0 + gl_FragCoord.x, (py + ½) = y1 − gl_FragCoord.y.
    vec2 ndc = vec2((pixelOrigin.x + gl_FragCoord.x) * ndcScale.x - 1.0,
                    1.0 - (pixelOrigin.y - gl_FragCoord.y) * ndcScale.y);
    vec3 q = vBase + ndc.x * vDx + ndc.y * vDy;
    if (any(lessThan(q, ownedLo)) || any(greaterThanEqual(q, ownedHiTest))) discard;
    float v = textureLod(volume, q * texScale + texOffset, 0.0).r;
    // NaN/Inf samples are transparent (bit test: immune to fast-math folding of isnan).
    if ((floatBitsToUint(v) & 0x7f800000u) == 0x7f800000u) discard;
    vec4 c = textureLod(transfer, v * tfMap.x + tfMap.y, 0.0);
    if (!(c.a > 0.0)) discard;
    // stepScale = |F + ndc.x·hw·R + ndc.y·hh·U| for an orthonormal frame.
    vec2 lateral = ndc * lateralScale;
    float stepScale = sqrt(1.0 + dot(lateral, lateral));
    // α' = 1 − (1 − α)^(Δs·stepScale/u), premultiplied.
    float a = 1.0 - pow(1.0 - c.a, alphaExponent * stepScale);
    outColor = vec4(c.rgb * a, a);
    outDepth = c.a >= depthThreshold ? vDepth : uintBitsToFloat(0x7f800000u);
}
)";

GLuint compileShader(GLenum type, const char* source) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = {0};
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        throw Error(fmt("OSMesa: shader compilation failed: ", log));
    }
    return shader;
}

void checkGl(const char* what) {
    const GLenum e = glGetError();
    if (e == GL_OUT_OF_MEMORY) throw Error(fmt("OpenGL: out of memory in ", what));
    if (e != GL_NO_ERROR)
        checkFailed(__FILE__, __LINE__, fmt("GL error 0x", std::hex, e, " in ", what));
}

}  // namespace

struct VolumeRenderer::Impl {
    OsmesaContext context;
    GLuint program = 0, vao = 0, vbo = 0, volumeTexture = 0, tfTexture = 0;
    GLuint fbo = 0, colorBuffer = 0, depthBuffer = 0;
    int fboWidth = 0, fboHeight = 0;  // renderbuffer capacity (grows, never shrinks)
    bool fboHasDepth = false;
    GLint maxRenderbuffer = 0, max3dTexture = 0, maxViewport[2] = {0, 0};

    // The brick.
    bool hasBrick = false;
    IndexFrame index;
    Box3d ownedIndex;
    glm::bvec3 closedHi{false};
    glm::dvec3 texScale{0.0}, texOffset{0.0};
    float minValue = 0.0f, maxValue = 0.0f;

    // Empty-space skipping: the brick's texels in cells of kCell³, each with the min/max of
    // the texels any sample inside it can touch. A frame draws only the bounding box of the
    // cells the transfer function makes visible: every sample outside it interpolates texels
    // whose value range maps to zero opacity, so it would add exactly nothing.
    static constexpr int kCell = 8;
    glm::ivec3 cells{0};
    std::vector<glm::vec2> cellRange;  // (min, max) per cell, x fastest; NaN-free
    glm::ivec3 texDims{0};
    Box3d indexDomain;

    void buildCells(const ResampledBrick& brick) {
        texDims = brick.dims;
        indexDomain = brick.indexDomain;
        cells = glm::max((brick.dims - 1 + kCell - 1) / kCell, glm::ivec3(1));
        cellRange.assign(static_cast<std::size_t>(cells.x) * cells.y * cells.z,
                         glm::vec2(std::numeric_limits<float>::infinity(),
                                   -std::numeric_limits<float>::infinity()));
        const glm::ivec3 d = brick.dims;
        for (int z = 0; z < d.z; ++z)
            for (int y = 0; y < d.y; ++y)
                for (int x = 0; x < d.x; ++x) {
                    const float v = brick.values[(static_cast<std::size_t>(z) * d.y + y) * d.x + x];
                    if (!std::isfinite(v)) continue;
                    // A sample in cell c touches texels kCell·c − 1 … kCell·(c + 1) + 1 (one
                    // texel of slack for float rounding of the texture coordinate).
                    const glm::ivec3 p(x, y, z);
                    const glm::ivec3 c0 = glm::max((p - 2) / kCell, glm::ivec3(0));
                    const glm::ivec3 c1 = glm::min((p + 1) / kCell, cells - 1);
                    for (int cz = c0.z; cz <= c1.z; ++cz)
                        for (int cy = c0.y; cy <= c1.y; ++cy)
                            for (int cx = c0.x; cx <= c1.x; ++cx) {
                                glm::vec2& r =
                                    cellRange[(static_cast<std::size_t>(cz) * cells.y + cy) *
                                                  cells.x +
                                              cx];
                                r.x = std::min(r.x, v);
                                r.y = std::max(r.y, v);
                            }
                }
    }

    // The part of `owned` where `tf` can produce opacity; empty when none.
    Box3d visibleRegion(const Box3d& owned, const TransferFunction& tf) const {
        glm::ivec3 lo(std::numeric_limits<int>::max()), hi(-1);
        for (int cz = 0; cz < cells.z; ++cz)
            for (int cy = 0; cy < cells.y; ++cy)
                for (int cx = 0; cx < cells.x; ++cx) {
                    const glm::vec2 r =
                        cellRange[(static_cast<std::size_t>(cz) * cells.y + cy) * cells.x + cx];
                    if (!(r.x <= r.y) || !(tf.maxOpacity(r.x, r.y) > 0.0f)) continue;
                    lo = glm::min(lo, glm::ivec3(cx, cy, cz));
                    hi = glm::max(hi, glm::ivec3(cx, cy, cz));
                }
        if (hi.x < 0) return {glm::dvec3(1.0), glm::dvec3(0.0)};
        Box3d box = owned;
        for (int a = 0; a < 3; ++a) {
            // Texel j sits at index position lo + j·(hi − lo)/(dims − 1).
            const double step =
                texDims[a] > 1 ? (indexDomain.hi[a] - indexDomain.lo[a]) / (texDims[a] - 1) : 0.0;
            box.lo[a] = std::max(owned.lo[a], indexDomain.lo[a] + lo[a] * kCell * step);
            box.hi[a] = std::min(owned.hi[a], indexDomain.lo[a] + (hi[a] + 1) * kCell * step);
        }
        return box;
    }

    struct {
        GLint pixelOrigin, ndcScale, ownedLo, ownedHiTest, texScale, texOffset, tfMap,
            alphaExponent, lateralScale, depthThreshold, volume, transfer;
    } loc{};

    Impl() {
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxRenderbuffer);
        glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3dTexture);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, maxViewport);
        const GLuint vs = compileShader(GL_VERTEX_SHADER, kVertexShader);
        const GLuint fs = compileShader(GL_FRAGMENT_SHADER, kFragmentShader);
        program = glCreateProgram();
        glAttachShader(program, vs);
        glAttachShader(program, fs);
        glLinkProgram(program);
        glDeleteShader(vs);
        glDeleteShader(fs);
        GLint ok = 0;
        glGetProgramiv(program, GL_LINK_STATUS, &ok);
        if (!ok) {
            char log[4096] = {0};
            glGetProgramInfoLog(program, sizeof log, nullptr, log);
            throw Error(fmt("OSMesa: shader link failed: ", log));
        }
        const auto u = [&](const char* name) { return glGetUniformLocation(program, name); };
        loc = {u("pixelOrigin"),  u("ndcScale"),       u("ownedLo"), u("ownedHiTest"),
               u("texScale"),     u("texOffset"),      u("tfMap"),   u("alphaExponent"),
               u("lateralScale"), u("depthThreshold"), u("volume"),  u("transfer")};

        glGenVertexArrays(1, &vao);
        glBindVertexArray(vao);
        glGenBuffers(1, &vbo);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        const GLsizei stride = sizeof(SliceVertex);
        const auto attrib = [&](GLuint i, GLint n, std::size_t offset) {
            glEnableVertexAttribArray(i);
            glVertexAttribPointer(i, n, GL_FLOAT, GL_FALSE, stride,
                                  reinterpret_cast<const void*>(offset));
        };
        attrib(0, 2, offsetof(SliceVertex, position));
        attrib(1, 1, offsetof(SliceVertex, depth));
        attrib(2, 3, offsetof(SliceVertex, base));
        attrib(3, 3, offsetof(SliceVertex, dx));
        attrib(4, 3, offsetof(SliceVertex, dy));

        // Trilinear, clamp to edge: the texture covers the owned region plus half a voxel.
        glGenTextures(1, &volumeTexture);
        glBindTexture(GL_TEXTURE_3D, volumeTexture);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
        // Linear between table entries, clamped at the ends: TransferFunction::lookup.
        glGenTextures(1, &tfTexture);
        glBindTexture(GL_TEXTURE_1D, tfTexture);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAX_LEVEL, 0);

        glGenFramebuffers(1, &fbo);
        glGenRenderbuffers(1, &colorBuffer);
        glGenRenderbuffers(1, &depthBuffer);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        checkGl("renderer setup");
    }

    ~Impl() {
        context.makeCurrent();
        glDeleteFramebuffers(1, &fbo);
        glDeleteRenderbuffers(1, &colorBuffer);
        glDeleteRenderbuffers(1, &depthBuffer);
        glDeleteTextures(1, &volumeTexture);
        glDeleteTextures(1, &tfTexture);
        glDeleteBuffers(1, &vbo);
        glDeleteVertexArrays(1, &vao);
        glDeleteProgram(program);
    }

    // Grows the renderbuffers to hold w×h (they are reused across frames).
    void ensureFramebuffer(int w, int h, bool withDepth) {
        const bool grow = w > fboWidth || h > fboHeight || (withDepth && !fboHasDepth);
        if (!grow) return;
        fboWidth = std::max(fboWidth, w);
        fboHeight = std::max(fboHeight, h);
        fboHasDepth = fboHasDepth || withDepth;
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glBindRenderbuffer(GL_RENDERBUFFER, colorBuffer);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, fboWidth, fboHeight);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  colorBuffer);
        if (fboHasDepth) {
            glBindRenderbuffer(GL_RENDERBUFFER, depthBuffer);
            glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, fboWidth, fboHeight);
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER,
                                      depthBuffer);
        }
        checkGl("framebuffer allocation");
        const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
        if (status != GL_FRAMEBUFFER_COMPLETE)
            throw Error(fmt("OpenGL: framebuffer of ", fboWidth, "x", fboHeight,
                            " RGBA32F is incomplete (status 0x", std::hex, status, ")"));
    }
};

VolumeRenderer::VolumeRenderer() : impl_(std::make_unique<Impl>()) {}
VolumeRenderer::~VolumeRenderer() = default;

std::string VolumeRenderer::glDescription() const { return impl_->context.description(); }

void VolumeRenderer::setBrick(const ResampledBrick& brick, const VolumeInfo& volume) {
    Impl& r = *impl_;
    const glm::ivec3 d = brick.dims;
    KDSWAP_CHECK(d.x >= 1 && d.y >= 1 && d.z >= 1);
    KDSWAP_CHECK_EQ(brick.values.size(), static_cast<std::size_t>(d.x) * d.y * d.z);
    if (d.x > r.max3dTexture || d.y > r.max3dTexture || d.z > r.max3dTexture)
        throw Error(fmt(volume.path, ": brick texture ", d.x, "x", d.y, "x", d.z,
                        " exceeds GL_MAX_3D_TEXTURE_SIZE ", r.max3dTexture,
                        "; expected more render ranks or a lower brick resolution"));
    for (int a = 0; a < 3; ++a)
        if (!(volume.spacing[a] != 0.0) || !std::isfinite(volume.spacing[a]))
            throw Error(fmt(volume.path, ": spacing ", volume.spacing[a],
                            ": expected a finite non-zero number"));
    r.context.makeCurrent();
    glBindTexture(GL_TEXTURE_3D, r.volumeTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, d.x, d.y, d.z, 0, GL_RED, GL_FLOAT,
                 brick.values.data());
    checkGl("brick texture upload");

    r.index = {volume.origin, volume.spacing};
    r.ownedIndex = brick.ownedIndexRegion;
    // The upper face is closed where it is the volume's boundary, so the last voxel plane is
    // drawn; elsewhere the neighbour owns it.
    for (int a = 0; a < 3; ++a) r.closedHi[a] = brick.ownedIndexRegion.hi[a] >= volume.dims[a] - 1;
    // tex = ((q − lo)/(hi − lo)·(dims − 1) + ½)/dims, the texel centres spanning the domain.
    for (int a = 0; a < 3; ++a) {
        const double lo = brick.indexDomain.lo[a], hi = brick.indexDomain.hi[a];
        if (hi > lo) {
            r.texScale[a] = (d[a] - 1) / ((hi - lo) * d[a]);
            r.texOffset[a] = 0.5 / d[a] - lo * r.texScale[a];
        } else {
            r.texScale[a] = 0.0;
            r.texOffset[a] = 0.5;
        }
    }
    r.minValue = brick.minValue;
    r.maxValue = brick.maxValue;
    r.buildCells(brick);
    r.hasBrick = true;
}

BrickImage VolumeRenderer::render(const RenderParams& params, const TransferFunction& tf) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    KDSWAP_CHECK_EQ(static_cast<int>(tf.table().size()), TransferFunction::kTableSize);
    const int W = params.width, H = params.height;
    const int maxSize = std::min({r.maxRenderbuffer, r.maxViewport[0], r.maxViewport[1]});
    if (W < 1 || H < 1 || W > maxSize || H > maxSize)
        throw Error(fmt("image size ", W, "x", H, ": expected 1 to ", maxSize,
                        " pixels per side (GL_MAX_RENDERBUFFER_SIZE)"));
    BrickImage out{Image(W, H, params.withDepth), Rect{}};

    // Nothing the transfer function can make visible: no GL work at all.
    if (!(tf.maxOpacity(r.minValue, r.maxValue) > 0.0f)) return out;
    // Draw only where the transfer function can show something; ownership still follows the
    // whole owned region, so the samples drawn are exactly those of the full brick.
    const Box3d visible = r.visibleRegion(r.ownedIndex, tf);
    if (visible.hi.x < visible.lo.x || visible.hi.y < visible.lo.y || visible.hi.z < visible.lo.z)
        return out;
    const CameraFrame frame = cameraFrame(params.camera, static_cast<double>(W) / H);
    const Rect rect = screenRect(frame, worldFromIndex(r.index, visible), W, H);
    if (rect.empty()) return out;
    const std::vector<SliceVertex> vertices =
        sliceTriangles(frame, r.index, visible, params.sampleDistance, W, H, rect);
    if (vertices.empty()) return out;
    const int w = rect.width(), h = rect.height();

    r.context.makeCurrent();
    r.ensureFramebuffer(w, h, params.withDepth);
    glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(params.withDepth ? 2 : 1, buffers);
    glViewport(0, 0, w, h);
    glScissor(0, 0, w, h);
    glEnable(GL_SCISSOR_TEST);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const float far[4] = {kNoDepth, 0.0f, 0.0f, 0.0f};
    glClearBufferfv(GL_COLOR, 0, zero);
    if (params.withDepth) glClearBufferfv(GL_COLOR, 1, far);

    // Back to front: C = Cs + (1 − αs)·Cd; depth keeps the nearest qualifying plane.
    glEnable(GL_BLEND);
    glBlendEquationi(0, GL_FUNC_ADD);
    glBlendFunci(0, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glBlendEquationi(1, GL_MIN);
    glBlendFunci(1, GL_ONE, GL_ONE);

    // The table as a texture; the lookup coordinate ((v − min)/(max − min)·(N − 1) + ½)/N
    // hits entry i exactly at its value, as TransferFunction::lookup does.
    constexpr int n = TransferFunction::kTableSize;
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, r.tfTexture);
    glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, n, 0, GL_RGBA, GL_FLOAT, tf.table().data());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, r.volumeTexture);
    const double tfScale = (n - 1) / ((tf.rangeMax() - tf.rangeMin()) * n);
    const double tfOffset = 0.5 / n - tf.rangeMin() * tfScale;

    glUseProgram(r.program);
    glUniform1i(r.loc.volume, 0);
    glUniform1i(r.loc.transfer, 1);
    glUniform2f(r.loc.pixelOrigin, static_cast<float>(rect.x0), static_cast<float>(rect.y1));
    glUniform2f(r.loc.ndcScale, static_cast<float>(2.0 / W), static_cast<float>(2.0 / H));
    const glm::vec3 lo(r.ownedIndex.lo);
    glm::vec3 hi(r.ownedIndex.hi);
    // q ≤ hi ⇔ q < nextafter(hi): one comparison for closed and open faces alike.
    for (int a = 0; a < 3; ++a)
        if (r.closedHi[a]) hi[a] = std::nextafter(hi[a], std::numeric_limits<float>::infinity());
    glUniform3f(r.loc.ownedLo, lo.x, lo.y, lo.z);
    glUniform3f(r.loc.ownedHiTest, hi.x, hi.y, hi.z);
    const glm::vec3 ts(r.texScale), to(r.texOffset);
    glUniform3f(r.loc.texScale, ts.x, ts.y, ts.z);
    glUniform3f(r.loc.texOffset, to.x, to.y, to.z);
    glUniform2f(r.loc.tfMap, static_cast<float>(tfScale), static_cast<float>(tfOffset));
    glUniform1f(r.loc.alphaExponent,
                static_cast<float>(params.sampleDistance / params.opacityUnitDistance));
    if (frame.orthographic)
        glUniform2f(r.loc.lateralScale, 0.0f, 0.0f);
    else
        glUniform2f(r.loc.lateralScale, static_cast<float>(frame.halfWidth),
                    static_cast<float>(frame.halfHeight));
    glUniform1f(r.loc.depthThreshold, params.depthThreshold);

    glBindVertexArray(r.vao);
    glBindBuffer(GL_ARRAY_BUFFER, r.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(SliceVertex)),
                 vertices.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));

    // Read back the rectangle; GL rows go bottom up, image rows top down.
    std::vector<glm::vec4> rgba(static_cast<std::size_t>(w) * h);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba.data());
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            out.image.at(rect.x0 + i, rect.y1 - 1 - j) = rgba[static_cast<std::size_t>(j) * w + i];
    if (params.withDepth) {
        std::vector<float> depth(static_cast<std::size_t>(w) * h);
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, depth.data());
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                const float t = depth[static_cast<std::size_t>(j) * w + i];
                out.image.depthAt(rect.x0 + i, rect.y1 - 1 - j) = std::isfinite(t) ? t : kNoDepth;
            }
    }
    glDisable(GL_SCISSOR_TEST);
    checkGl("brick render");
    out.rect = rect;
    return out;
}

}  // namespace kdswap::node
