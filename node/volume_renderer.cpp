// The brick renderer: the brick as a GL_R32F 3D texture, its gradient as a GL_RGBA16F one
// (node/gradient_texture.h, built on the first frame whose style needs it), its macro cells (value
// ranges, and per frame their occupancy) as two small 3D textures, the transfer function as a
// 1024-entry RGBA32F 1D texture, its pre-integration table as a 256² RGBA32F 2D texture (rebuilt
// only when the table or the step changes), the gradient-opacity table as a 1D texture. A frame
// draws either one quad over the brick's rectangle with the ray-casting program, or the slice
// triangles back to front with the slicing program (then the caps), into a float framebuffer
// object the size of the rectangle, and reads it back into the compositor's frame in place.
#include "node/volume_renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "node/empty_space.h"
#include "node/fused_layers.h"
#include "node/gl_helpers.h"
#include "node/gradient_texture.h"
#include "node/osmesa_context.h"
#include "node/program_cache.h"
#include "node/slicing.h"
#include "node/style_uniforms.h"
#include "src/log.h"
#include "src/preintegration.h"

namespace kdswap::node {

void setRenderThreads(int threads) {
    if (threads < 1 || std::getenv("LP_NUM_THREADS")) return;
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);
}

namespace {

// GL takes a vertex attribute's offset into the bound buffer as a pointer.
const void* bufferOffset(std::size_t bytes) {
    return reinterpret_cast<const void*>(bytes);  // NOLINT(performance-no-int-to-ptr)
}

glm::vec3 v3(const glm::dvec3& v) { return glm::vec3(v); }

// Texture units.
enum Unit : int {
    kVolumeUnit = 0,
    kTransferUnit,
    kPreintUnit,
    kGradientUnit,
    kOccupancyUnit,
    kCellRangeUnit,
    kEnterUnit,
    kLeaveUnit,
    kFrontUnit,
    kPreintHalfUnit,
    kGradientFieldUnit,
    kLayerUnit = 12  // fused volumes: 4 units each (node/fused_layers.h)
};

// Pre-integration: a second difference along the ray above this many table bins may hide a
// segment whose midpoint is a bin off its chord (a quadratic's midpoint is off by d2/8).
constexpr double kCurveBins = 4.0;

// Proxy blocks are this many macro cells a side (32 texels).
constexpr int kProxyCells = 4;

// One vertex of the proxy geometry: clip position (w = view depth in perspective) and the
// view depth itself.
struct ProxyVertex {
    float position[4];
    float depth;
};

// The 36 vertices (12 triangles) of each block's faces in the rectangle's viewport (row j =
// frame row rect.y0 + j); false when a corner lies at or behind a perspective eye (the caller
// then marches the whole ray box).
bool proxyTriangles(const CameraFrame& camera, const IndexFrame& index,
                    const std::vector<Box3d>& blocks, int width, int height, const Rect& rect,
                    std::vector<ProxyVertex>& out) {
    out.clear();
    out.reserve(blocks.size() * 36);
    const double rw = rect.width(), rh = rect.height();
    ProxyVertex corner[8];
    for (const Box3d& b : blocks) {
        const Box3d world = worldFromIndex(index, b);
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 v = world.corner(i) - camera.eye;
            const double t = glm::dot(v, camera.forward);
            if (!camera.orthographic && !(t > 1e-6 * glm::length(v))) return false;
            const double w = camera.orthographic ? 1.0 : t;
            const glm::dvec2 ndc(glm::dot(v, camera.right) / (w * camera.halfWidth),
                                 glm::dot(v, camera.up) / (w * camera.halfHeight));
            const double px = (ndc.x + 1.0) * 0.5 * width - rect.x0;
            const double py = (1.0 - ndc.y) * 0.5 * height - rect.y0;
            corner[i] = {
                {static_cast<float>((2.0 * px / rw - 1.0) * w),
                 static_cast<float>((2.0 * py / rh - 1.0) * w), 0.0f, static_cast<float>(w)},
                static_cast<float>(t)};
        }
        // Corner i has bit 0 = x, bit 1 = y, bit 2 = z (Box3d::corner).
        static const int faces[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                        {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
        for (const auto& f : faces)
            for (int k : {0, 1, 2, 0, 2, 3}) out.push_back(corner[f[k]]);
    }
    return true;
}

}  // namespace

struct VolumeRenderer::Impl {
    OsmesaContext context;
    ProgramCache programs;
    GLuint sliceVao = 0, sliceVbo = 0, quadVao = 0, quadVbo = 0;
    GLuint volumeTexture = 0, tfTexture = 0, preintTexture = 0, gradientTexture = 0;
    GLuint preintHalfTexture = 0;
    GLuint occupancyTexture = 0, cellRangeTexture = 0, counterBuffer = 0;
    GLuint fbo = 0, colorBuffer = 0, depthBuffer = 0;
    GLuint proxyFbo = 0, enterTexture = 0, leaveTexture = 0, proxyVao = 0, proxyVbo = 0;
    GLuint frontTexture = 0;
    int fboWidth = 0, fboHeight = 0;  // renderbuffer capacity (grows, never shrinks)
    bool fboHasDepth = false;
    GLint maxRenderbuffer = 0, max3dTexture = 0, maxViewport[2] = {0, 0};

    // The brick.
    bool hasBrick = false;
    IndexFrame index;
    glm::ivec3 volumeDims{0};
    Box3d ownedIndex;
    glm::bvec3 closedHi{false};
    glm::dvec3 texScale{0.0}, texOffset{0.0};
    float minValue = 0.0f, maxValue = 0.0f;
    EmptySpaceGrid cells;
    // The brick's layout (its texels stay in the volume texture) for the gradient texture.
    ResampledBrick brickLayout;
    std::unique_ptr<GradientTexture> gradientField;
    bool hasGradientField = false;
    FusedLayers fused;  // every volume's textures, for fused frames

    // What the textures hold now, so unchanged tables are not uploaded or rebuilt again.
    std::uint64_t tfHash = 0, preintKey = 0, gradientHash = 0, occupancyKey = 0;
    std::uint64_t fusedOccupancyKey = 0;  // what a fused frame last left in the occupancy texture
    std::vector<std::uint8_t> occupancy;

    Impl() {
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
        // Linear between table entries, clamped at the ends: TransferFunction::lookup.
        glGenTextures(1, &tfTexture);
        glBindTexture(GL_TEXTURE_1D, tfTexture);
        textureParameters(GL_TEXTURE_1D, GL_LINEAR);
        glGenTextures(1, &preintHalfTexture);
        glBindTexture(GL_TEXTURE_2D, preintHalfTexture);
        textureParameters(GL_TEXTURE_2D, GL_LINEAR);
        glGenTextures(1, &preintTexture);
        glBindTexture(GL_TEXTURE_2D, preintTexture);
        textureParameters(GL_TEXTURE_2D, GL_LINEAR);
        glGenTextures(1, &gradientTexture);
        glBindTexture(GL_TEXTURE_1D, gradientTexture);
        textureParameters(GL_TEXTURE_1D, GL_LINEAR);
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

    ~Impl() {
        context.makeCurrent();
        gradientField.reset();
        glDeleteFramebuffers(1, &fbo);
        glDeleteRenderbuffers(1, &colorBuffer);
        glDeleteRenderbuffers(1, &depthBuffer);
        glDeleteFramebuffers(1, &proxyFbo);
        glDeleteTextures(1, &enterTexture);
        glDeleteTextures(1, &leaveTexture);
        glDeleteTextures(1, &frontTexture);
        glDeleteBuffers(1, &proxyVbo);
        glDeleteVertexArrays(1, &proxyVao);
        const GLuint textures[] = {volumeTexture,   tfTexture,        preintTexture,
                                   gradientTexture, occupancyTexture, cellRangeTexture};
        glDeleteTextures(6, textures);
        glDeleteTextures(1, &preintHalfTexture);
        glDeleteBuffers(1, &counterBuffer);
        glDeleteBuffers(1, &sliceVbo);
        glDeleteBuffers(1, &quadVbo);
        glDeleteVertexArrays(1, &sliceVao);
        glDeleteVertexArrays(1, &quadVao);
    }

    // `box` (index space) grown by one ray step each way, within the owned region: segments and
    // isosurface crossings reach a step beyond their sample.
    Box3d grownByAStep(const Box3d& box, const CameraFrame& camera, double sampleDistance) const {
        const double maxStepScale =
            camera.orthographic ? 1.0 : camera.stepScale(glm::dvec2(1.0, 1.0));
        const glm::dvec3 reach = sampleDistance * maxStepScale / glm::abs(index.spacing);
        return {glm::max(box.lo - reach - 1.0, ownedIndex.lo),
                glm::min(box.hi + reach + 1.0, ownedIndex.hi)};
    }

    // An image of W×H pixels must fit the renderbuffer and the viewport.
    void checkImageSize(int W, int H) const {
        const int maxSize = std::min({maxRenderbuffer, maxViewport[0], maxViewport[1]});
        if (W < 1 || H < 1 || W > maxSize || H > maxSize)
            throw Error(fmt("image size ", W, "x", H, ": expected 1 to ", maxSize,
                            " pixels per side (GL_MAX_RENDERBUFFER_SIZE)"));
    }

    // Grows the renderbuffers to hold w×h (they are reused across frames).
    void ensureFramebuffer(int w, int h, bool withDepth) {
        if (w <= fboWidth && h <= fboHeight && (!withDepth || fboHasDepth)) return;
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
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error(
                fmt("OSMesa: cannot make a ", fboWidth, "x", fboHeight, " float framebuffer"));
        // The proxy pass's two depth targets, sampled by the ray-casting pass.
        glBindFramebuffer(GL_FRAMEBUFFER, proxyFbo);
        GLenum attachment = GL_COLOR_ATTACHMENT0;
        for (GLuint t : {enterTexture, leaveTexture}) {
            glBindTexture(GL_TEXTURE_2D, t);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, fboWidth, fboHeight, 0, GL_RED, GL_FLOAT,
                         nullptr);
            glFramebufferTexture2D(GL_FRAMEBUFFER, attachment++, GL_TEXTURE_2D, t, 0);
        }
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error(
                fmt("OSMesa: cannot make a ", fboWidth, "x", fboHeight, " proxy framebuffer"));
        checkGl("framebuffer");
    }

    // The per-frame tables, uploaded or rebuilt only when they changed.
    void updateTables(const RenderParams& params, const TransferFunction& tf,
                      const GradientOpacity* go) {
        constexpr int n = TransferFunction::kTableSize;
        const std::uint64_t h = hashBytes(tf.table().data(), n * sizeof(glm::vec4),
                                          hashBytes(&params.tfRangeMin, 2 * sizeof(double)));
        if (h != tfHash) {
            glActiveTexture(GL_TEXTURE0 + kTransferUnit);
            glBindTexture(GL_TEXTURE_1D, tfTexture);
            glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, n, 0, GL_RGBA, GL_FLOAT, tf.table().data());
            tfHash = h;
        }
        if (params.classification == Classification::Pre &&
            params.style.projection == Projection::Composite) {
            const double length = params.sampleDistance, unit = params.opacityUnitDistance;
            const std::uint64_t key =
                hashBytes(&unit, sizeof unit, hashBytes(&length, sizeof length, h));
            if (key != preintKey) {
                // Segments of the step, and of half of it for curved segments.
                constexpr int m = PreintegrationTable::kSize;
                const std::pair<double, std::pair<int, GLuint>> tables[] = {
                    {length, {kPreintUnit, preintTexture}},
                    {0.5 * length, {kPreintHalfUnit, preintHalfTexture}}};
                for (const auto& [l, unitTexture] : tables) {
                    const PreintegrationTable table(tf, l, unit);
                    glActiveTexture(GL_TEXTURE0 + unitTexture.first);
                    glBindTexture(GL_TEXTURE_2D, unitTexture.second);
                    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, m, m, 0, GL_RGBA, GL_FLOAT,
                                 table.table().data());
                }
                preintKey = key;
            }
        }
        if (params.style.gradientOpacity) {
            KDSWAP_CHECK(go != nullptr);
            KDSWAP_CHECK_EQ(static_cast<int>(go->table.size()), GradientOpacity::kTableSize);
            const std::uint64_t g = hashBytes(go->table.data(), go->table.size() * sizeof(float));
            if (g != gradientHash) {
                glActiveTexture(GL_TEXTURE0 + kGradientUnit);
                glBindTexture(GL_TEXTURE_1D, gradientTexture);
                glTexImage1D(GL_TEXTURE_1D, 0, GL_R32F, GradientOpacity::kTableSize, 0, GL_RED,
                             GL_FLOAT, go->table.data());
                gradientHash = g;
            }
        }
        glActiveTexture(GL_TEXTURE0);
        checkGl("tables");
    }

    // The gradient texture, built on the first frame that needs it after setBrick.
    void ensureGradientField() {
        if (hasGradientField) return;
        if (!gradientField) gradientField = std::make_unique<GradientTexture>();
        gradientField->build(volumeTexture, brickLayout.dims,
                             gradientSteps(brickLayout, index.spacing));
        hasGradientField = true;
    }

    // The cells the frame's classification can show, uploaded when they changed.
    void updateOccupancy(const RenderParams& params, const TransferFunction& tf, double widen) {
        const VolumeStyle& st = params.style;
        std::uint64_t key = hashBytes(&widen, sizeof widen, tfHash);
        key = hashBytes(&st.projection, sizeof st.projection, key);
        float isos[kMaxIsosurfaces] = {};
        const int isoCount = st.projection == Projection::Composite ? st.isoCount : 0;
        for (int i = 0; i < isoCount; ++i) isos[i] = st.iso[i].value;
        key = hashBytes(isos, sizeof isos, hashBytes(&isoCount, sizeof isoCount, key));
        if (key == occupancyKey) return;
        fusedOccupancyKey = 0;
        occupancy = st.projection == Projection::Composite
                        ? cells.occupancy(tf, widen, isos, isoCount)
                        : cells.finiteCells();
        const glm::ivec3 c = cells.cells();
        glActiveTexture(GL_TEXTURE0 + kOccupancyUnit);
        glBindTexture(GL_TEXTURE_3D, occupancyTexture);
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, c.x, c.y, c.z, 0, GL_RED, GL_UNSIGNED_BYTE,
                     occupancy.data());
        glActiveTexture(GL_TEXTURE0);
        checkGl("occupancy");
        occupancyKey = key;
    }

    void bindTextures() {
        const std::pair<int, std::pair<GLenum, GLuint>> units[] = {
            {kVolumeUnit, {GL_TEXTURE_3D, volumeTexture}},
            {kTransferUnit, {GL_TEXTURE_1D, tfTexture}},
            {kPreintUnit, {GL_TEXTURE_2D, preintTexture}},
            {kPreintHalfUnit, {GL_TEXTURE_2D, preintHalfTexture}},
            {kGradientUnit, {GL_TEXTURE_1D, gradientTexture}},
            {kOccupancyUnit, {GL_TEXTURE_3D, occupancyTexture}},
            {kCellRangeUnit, {GL_TEXTURE_3D, cellRangeTexture}},
            {kGradientFieldUnit,
             {GL_TEXTURE_3D, hasGradientField ? gradientField->id() : GLuint(0)}}};
        for (const auto& [unit, tex] : units) {
            glActiveTexture(GL_TEXTURE0 + unit);
            glBindTexture(tex.first, tex.second);
        }
        glActiveTexture(GL_TEXTURE0);
    }

    void setUniforms(Program& prog, const RenderParams& params, const CameraFrame& frame,
                     const TransferFunction& tf, const GradientOpacity* go, const Rect& rect,
                     const Box3d& rayBox) {
        const GLuint id = prog.id();
        const auto u1f = [&](const char* name, double v) {
            glProgramUniform1f(id, prog.location(name), static_cast<float>(v));
        };
        const auto u2f = [&](const char* name, double a, double b) {
            glProgramUniform2f(id, prog.location(name), static_cast<float>(a),
                               static_cast<float>(b));
        };
        const auto u3f = [&](const char* name, const glm::vec3& v) {
            glProgramUniform3f(id, prog.location(name), v.x, v.y, v.z);
        };
        const auto u1i = [&](const char* name, int v) {
            glProgramUniform1i(id, prog.location(name), v);
        };
        const int W = params.width, H = params.height;
        const glm::dvec3 s = index.spacing;
        const VolumeStyle& st = params.style;

        u1i("volume", kVolumeUnit);
        u1i("transfer", kTransferUnit);
        u1i("preint", kPreintUnit);
        u1i("preintHalf", kPreintHalfUnit);
        u1i("gradOpacity", kGradientUnit);
        u1i("occupancy", kOccupancyUnit);
        u1i("cellRange", kCellRangeUnit);
        u1i("rayEnter", kEnterUnit);
        u1i("rayLeave", kLeaveUnit);
        u1i("frontTransmittance", kFrontUnit);
        u1i("gradientField", kGradientFieldUnit);
        u1f("gradientScale", hasGradientField ? gradientField->scale() : 1.0f);
        u1f("pixelStride", 1.0);

        u2f("pixelOrigin", rect.x0, rect.y0);
        u2f("ndcScale", 2.0 / W, 2.0 / H);
        // Index coordinates of p = pointAt(ndc, t): q = (p − origin)/spacing.
        u3f("qEye", v3((frame.eye - index.origin) / s));
        u3f("qForward", v3(frame.forward / s));
        u3f("qRight", v3(frame.halfWidth * frame.right / s));
        u3f("qUp", v3(frame.halfHeight * frame.up / s));
        u3f("wForward", v3(frame.forward));
        u3f("wRight", v3(frame.halfWidth * frame.right));
        u3f("wUp", v3(frame.halfHeight * frame.up));
        u1f("ds", params.sampleDistance);

        const glm::vec3 lo(ownedIndex.lo);
        glm::vec3 hi(ownedIndex.hi);
        // q ≤ hi ⇔ q < nextafter(hi): one comparison for closed and open faces alike.
        for (int a = 0; a < 3; ++a)
            if (closedHi[a]) hi[a] = std::nextafter(hi[a], std::numeric_limits<float>::infinity());
        u3f("ownedLo", lo);
        u3f("ownedHiTest", hi);
        u3f("volumeHi", glm::vec3(volumeDims - 1));
        u3f("texScale", v3(texScale));
        u3f("texOffset", v3(texOffset));

        // The table as a texture: ((v − min)/(max − min)·(N − 1) + ½)/N hits entry i exactly at
        // its value, as TransferFunction::lookup does.
        constexpr int n = TransferFunction::kTableSize;
        const double tfScale = (n - 1) / ((tf.rangeMax() - tf.rangeMin()) * n);
        u2f("tfMap", tfScale, 0.5 / n - tf.rangeMin() * tfScale);
        u1f("alphaExponent", params.sampleDistance / params.opacityUnitDistance);
        constexpr int m = PreintegrationTable::kSize;
        const double preScale = (m - 1) / ((tf.rangeMax() - tf.rangeMin()) * m);
        u2f("preMap", preScale, 0.5 / m - tf.rangeMin() * preScale);
        u1f("preLinear", (tf.rangeMax() - tf.rangeMin()) / (m - 1));
        u1f("preCurve", kCurveBins * (tf.rangeMax() - tf.rangeMin()) / (m - 1));
        u1f("depthThreshold", params.depthThreshold);

        u1f("gradientEpsilon", params.gradientEpsilon);
        bindStyle(prog, st, 0);
        if (st.gradientOpacity && go) {
            constexpr int g = GradientOpacity::kTableSize;
            const double goScale = (g - 1) / (go->max * g);
            u2f("goMap", goScale, 0.5 / g);
        }
        float isoValues[kMaxIsosurfaces] = {};
        glm::vec4 isoColours[kMaxIsosurfaces];
        for (int i = 0; i < st.isoCount; ++i)
            isoValues[i] = st.iso[i].value, isoColours[i] = st.iso[i].rgba;
        if (st.isoCount > 0) {
            glProgramUniform1fv(id, prog.location("isoValue[0]"), st.isoCount, isoValues);
            glProgramUniform4fv(id, prog.location("isoColour[0]"), st.isoCount, &isoColours[0].x);
        }

        // Clipping in index space: (p − o)·n ≥ 0 with p = origin + q·s is
        // q·(s·n) + (origin − o)·n ≥ 0.
        const Clipping& c = params.clip;
        if (c.planeCount > 0) {
            glm::vec4 planes[kMaxClipPlanes];
            glm::vec3 normals[kMaxClipPlanes];
            for (int i = 0; i < c.planeCount; ++i) {
                const ClipPlane& pl = c.planes[i];
                planes[i] =
                    glm::vec4(v3(s * pl.normal),
                              static_cast<float>(glm::dot(index.origin - pl.point, pl.normal)));
                normals[i] = v3(pl.normal);
            }
            glProgramUniform4fv(id, prog.location("clipPlane[0]"), c.planeCount, &planes[0].x);
            glProgramUniform3fv(id, prog.location("clipNormal[0]"), c.planeCount, &normals[0].x);
        }
        if (c.box) {
            const glm::dvec3 a = (c.boxWorld.lo - index.origin) / s;
            const glm::dvec3 b = (c.boxWorld.hi - index.origin) / s;
            u3f("clipBoxLo", v3(glm::min(a, b)));
            u3f("clipBoxHi", v3(glm::max(a, b)));
        }
        u3f("spacingSign",
            glm::vec3(s.x < 0 ? -1.0f : 1.0f, s.y < 0 ? -1.0f : 1.0f, s.z < 0 ? -1.0f : 1.0f));
        u1f("capGain", c.capGain);

        u1f("ertThreshold", params.earlyTermination);
        u3f("rayLo", v3(rayBox.lo));
        u3f("rayHi", v3(rayBox.hi));
        u3f("cellOrigin", v3(cells.origin()));
        u3f("cellSize", v3(cells.size()));
        const glm::ivec3 cc = cells.cells();
        glProgramUniform3i(id, prog.location("cellCount"), cc.x, cc.y, cc.z);
    }
};

VolumeRenderer::VolumeRenderer() : impl_(std::make_unique<Impl>()) {}
VolumeRenderer::~VolumeRenderer() = default;

std::vector<glm::vec4> VolumeRenderer::gradientTexels() {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    r.context.makeCurrent();
    r.ensureGradientField();
    std::vector<glm::vec4> texels = r.gradientField->read();
    checkGl("gradient read-back");
    return texels;
}

std::string VolumeRenderer::glDescription() const { return impl_->context.description(); }

void VolumeRenderer::addLayer(const ResampledBrick& brick, bool label) {
    impl_->context.makeCurrent();
    impl_->fused.add(brick, label);
}

void VolumeRenderer::setBrick(const ResampledBrick& brick, const VolumeInfo& volume, bool label) {
    Impl& r = *impl_;
    r.context.makeCurrent();
    const glm::ivec3 d = brick.dims;
    if (d.x > r.max3dTexture || d.y > r.max3dTexture || d.z > r.max3dTexture)
        throw Error(fmt("brick texture ", d.x, "x", d.y, "x", d.z,
                        ": exceeds GL_MAX_3D_TEXTURE_SIZE ", r.max3dTexture,
                        "; use a smaller --brick-res or more ranks"));
    r.index.origin = volume.origin;
    r.index.spacing = volume.spacing;
    r.volumeDims = volume.dims;
    r.ownedIndex = brick.ownedIndexRegion;
    // A sample exactly on the volume's upper face belongs to the brick at that face; every
    // other face is half-open, so a sample on a face shared by two bricks is drawn once.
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
    r.brickLayout.dims = brick.dims;
    r.brickLayout.indexDomain = brick.indexDomain;
    r.brickLayout.ownedIndexRegion = brick.ownedIndexRegion;
    r.hasBrick = true;
    r.fused.setFirst(r.volumeTexture, brick, volume.spacing, label);
    uploadFirst(brick);
}

void VolumeRenderer::updateBrick(int volume, const ResampledBrick& brick) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(brick.dims == r.brickLayout.dims);
    r.context.makeCurrent();
    r.fused.replace(volume, brick);
    if (volume == 0) uploadFirst(brick);
}

void VolumeRenderer::setRate(int volume, const ResampledBrick& rate) {
    impl_->context.makeCurrent();
    impl_->fused.setRate(volume, rate);
}

void VolumeRenderer::uploadFirst(const ResampledBrick& brick) {
    Impl& r = *impl_;
    const glm::ivec3 d = brick.dims;
    KDSWAP_CHECK_EQ(static_cast<long long>(brick.values.size()),
                    static_cast<long long>(d.x) * d.y * d.z);
    glActiveTexture(GL_TEXTURE0 + kVolumeUnit);
    glBindTexture(GL_TEXTURE_3D, r.volumeTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, d.x, d.y, d.z, 0, GL_RED, GL_FLOAT,
                 brick.values.data());
    checkGl("brick upload");
    r.minValue = brick.minValue;
    r.maxValue = brick.maxValue;
    // The first layer's grid, built from these texels already (FusedLayers::uploadValues):
    // a copy of its cells' ranges, not a second pass over the 256³ texels.
    r.cells = r.fused.cells();
    // The cells' value ranges, for the projections' leaps.
    const glm::ivec3 c = r.cells.cells();
    glActiveTexture(GL_TEXTURE0 + kCellRangeUnit);
    glBindTexture(GL_TEXTURE_3D, r.cellRangeTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_RG32F, c.x, c.y, c.z, 0, GL_RG, GL_FLOAT,
                 r.cells.ranges().data());
    glActiveTexture(GL_TEXTURE0);
    checkGl("cell ranges");
    r.occupancyKey = 0;
    r.brickLayout.minValue = brick.minValue;
    r.brickLayout.maxValue = brick.maxValue;
    r.hasGradientField = false;
}

// What a frame of this brick draws, decided before any GL work.
struct VolumeRenderer::Plan {
    bool draws = false;
    CameraFrame camera;
    Box3d box;  // index space: where samples worth taking lie
    Rect rect;  // the pixels whose rays can meet it
    ShaderVariant variant;
};

VolumeRenderer::Plan VolumeRenderer::plan(const RenderParams& params, const TransferFunction& tf,
                                          const GradientOpacity* gradientOpacity) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    KDSWAP_CHECK_EQ(static_cast<int>(tf.table().size()), TransferFunction::kTableSize);
    const int W = params.width, H = params.height;
    r.checkImageSize(W, H);
    Plan plan;
    const VolumeStyle& st = params.style;
    const bool composite = st.projection == Projection::Composite;
    const bool pre = composite && params.classification == Classification::Pre;
    const int isoCount = composite ? st.isoCount : 0;
    // Pre-integration looks the table up bilinearly, a bin beyond the segment's values.
    const double widen =
        pre ? (tf.rangeMax() - tf.rangeMin()) / (PreintegrationTable::kSize - 1) : 0.0;
    // A brick the classification cannot make visible does no GL work (projections look at
    // every finite value).
    if (composite && params.emptySpaceSkipping) {
        bool visible = tf.maxOpacity(r.minValue - widen, r.maxValue + widen) > 0.0f;
        for (int i = 0; i < isoCount && !visible; ++i)
            visible = st.iso[i].value >= r.minValue && st.iso[i].value <= r.maxValue;
        if (!visible) return plan;
    }

    r.context.makeCurrent();
    if (st.needsGradient()) r.ensureGradientField();
    r.updateTables(params, tf, gradientOpacity);
    r.updateOccupancy(params, tf, widen);
    Box3d box =
        params.emptySpaceSkipping ? r.cells.occupiedBox(r.occupancy, r.ownedIndex) : r.ownedIndex;
    if (box.hi.x < box.lo.x || box.hi.y < box.lo.y || box.hi.z < box.lo.z) return plan;
    plan.camera = cameraFrame(params.camera, static_cast<double>(W) / H);
    // Segments (pre-integration) and isosurface crossings reach one step beyond a sample:
    // those starting in an empty cell next to an occupied one still count.
    if (pre || isoCount > 0) box = r.grownByAStep(box, plan.camera, params.sampleDistance);
    plan.box = box;
    plan.rect = screenRect(plan.camera, worldFromIndex(r.index, box), W, H);
    if (plan.rect.empty()) return plan;

    ShaderVariant& v = plan.variant;
    v.method = params.method;
    v.orthographic = plan.camera.orthographic;
    v.preintegrated = pre;
    v.projection = st.projection;
    v.shading = composite ? st.shading : Shading::None;
    v.silhouettes = composite && st.silhouettes.enabled;
    v.gradientOpacity = composite && st.gradientOpacity;
    v.depthCue = composite && st.depthCue.enabled;
    v.isoCount = isoCount;
    v.clipPlanes = params.clip.planeCount;
    v.clipBox = params.clip.box;
    v.capping = composite && params.clip.active() && params.clip.capping;
    v.withDepth = params.withDepth;
    // A projection's depth is its first sample over the threshold: no leaps past it.
    v.leap = params.emptySpaceSkipping && (composite || !params.withDepth);
    plan.draws = true;
    return plan;
}

VolumeRenderer::Plan VolumeRenderer::planFused(const FrameMessage& message) {
    Impl& r = *impl_;
    const RenderParams& params = message.params;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    const int W = params.width, H = params.height;
    r.checkImageSize(W, H);
    Plan plan;
    plan.box = r.ownedIndex;
    // Projections look at every finite value: no box but the brick's, no leaps.
    const bool composite = params.style.projection == Projection::Composite;
    // The cells some volume can show, before any GL work: the rays' box (none: the brick draws
    // nothing), and the cells the rays leap over.
    std::vector<std::uint8_t> occupancy;
    if (params.emptySpaceSkipping && composite) {
        occupancy = r.fused.occupancy(message);
        plan.box = r.fused.cells().occupiedBox(occupancy, r.ownedIndex);
        if (plan.box.hi.x < plan.box.lo.x || plan.box.hi.y < plan.box.lo.y ||
            plan.box.hi.z < plan.box.lo.z)
            return plan;
    }
    r.context.makeCurrent();
    r.fused.update(message);
    plan.camera = cameraFrame(params.camera, static_cast<double>(W) / H);
    // Isosurface crossings reach one step beyond a sample, as in plan().
    bool isos = false;
    for (int i = 0; i < params.volumeCount; ++i)
        isos =
            isos || (composite && params.layers[i].visible && params.layers[i].style.isoCount > 0);
    if (isos && params.emptySpaceSkipping)
        plan.box = r.grownByAStep(plan.box, plan.camera, params.sampleDistance);
    const std::uint64_t key = hashBytes(occupancy.data(), occupancy.size());
    if (params.emptySpaceSkipping && composite && key != r.fusedOccupancyKey) {
        // The occupancy texture is shared with the single-volume path, which then rebuilds it.
        const glm::ivec3 c = r.fused.cells().cells();
        glActiveTexture(GL_TEXTURE0 + kOccupancyUnit);
        glBindTexture(GL_TEXTURE_3D, r.occupancyTexture);
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, c.x, c.y, c.z, 0, GL_RED, GL_UNSIGNED_BYTE,
                     occupancy.data());
        glActiveTexture(GL_TEXTURE0);
        checkGl("fused occupancy");
        r.occupancyKey = 0;
        r.fusedOccupancyKey = key;
    }
    plan.rect = screenRect(plan.camera, worldFromIndex(r.index, plan.box), W, H);
    if (plan.rect.empty()) return plan;
    ShaderVariant& v = plan.variant;
    v.method = params.method;
    v.orthographic = plan.camera.orthographic;
    v.fusedVolumes = params.volumeCount;
    v.fusionMode = static_cast<int>(params.fusion);
    v.projection = params.style.projection;
    for (int i = 0; i < params.volumeCount; ++i)
        v.layerFeatures[i] = r.fused.features(i, params.layers[i]);
    v.clipPlanes = params.clip.planeCount;
    v.clipBox = params.clip.box;
    v.withDepth = params.withDepth;
    v.leap = params.emptySpaceSkipping && composite;
    plan.draws = true;
    return plan;
}

std::vector<float> VolumeRenderer::cornerOpacity(const RenderParams& params,
                                                 const TransferFunction& tf,
                                                 const GradientOpacity* gradientOpacity,
                                                 int tileSize) {
    Impl& r = *impl_;
    KDSWAP_CHECK_GE(tileSize, 1);
    // The corners of tileGrid(): ⌈W/tileSize⌉ + 1 by ⌈H/tileSize⌉ + 1.
    const int cols = (params.width + tileSize - 1) / tileSize + 1;
    const int rows = (params.height + tileSize - 1) / tileSize + 1;
    std::vector<float> alpha(static_cast<std::size_t>(cols) * rows, 0.0f);
    Plan p = plan(params, tf, gradientOpacity);
    if (!p.draws || params.style.projection != Projection::Composite) return alpha;
    // The corners of the tiles the brick's rectangle touches, one ray each: corner (i, j) is
    // frame pixel (tileSize·i, tileSize·j).
    const int c0 = p.rect.x0 / tileSize, r0 = p.rect.y0 / tileSize;
    const int c1 = std::min(cols - 1, (p.rect.x1 + tileSize - 1) / tileSize);
    const int r1 = std::min(rows - 1, (p.rect.y1 + tileSize - 1) / tileSize);
    const int w = c1 - c0 + 1, h = r1 - r0 + 1;
    ShaderVariant v = p.variant;
    v.method = RenderMethod::Raycast;  // one ray a corner whatever the method
    v.withDepth = false;
    v.capping = false;
    v.proxy = false;
    r.ensureFramebuffer(w, h, false);
    glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
    const GLenum buffer = GL_COLOR_ATTACHMENT0;
    glDrawBuffers(1, &buffer);
    glViewport(0, 0, w, h);
    glScissor(0, 0, w, h);
    glEnable(GL_SCISSOR_TEST);
    r.bindTextures();
    Program& prog = r.programs.get(v);
    r.setUniforms(prog, params, p.camera, tf, gradientOpacity,
                  Rect{c0 * tileSize, r0 * tileSize, 0, 0}, p.box);
    glProgramUniform1f(prog.id(), prog.location("pixelStride"), static_cast<float>(tileSize));
    glDisable(GL_BLEND);
    glUseProgram(prog.id());
    glBindVertexArray(r.quadVao);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    std::vector<glm::vec4> rgba(static_cast<std::size_t>(w) * h);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba.data());
    glDisable(GL_SCISSOR_TEST);
    checkGl("occlusion pass");
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            alpha[static_cast<std::size_t>(r0 + j) * cols + c0 + i] =
                rgba[static_cast<std::size_t>(j) * w + i].a;
    return alpha;
}

void VolumeRenderer::render(const RenderParams& params, const TransferFunction& tf,
                            const GradientOpacity* gradientOpacity, comp::Frame& frame,
                            RenderCounters* counters, bool countSamples,
                            const std::vector<float>* frontTransmittance, int tileSize,
                            const FrameMessage* fused) {
    Impl& r = *impl_;
    const int W = params.width, H = params.height;
    KDSWAP_CHECK(frame.format == comp::PixelFormat::Rgba32f);
    KDSWAP_CHECK_EQ(frame.width, W);
    KDSWAP_CHECK_EQ(frame.height, H);
    KDSWAP_CHECK_EQ(frame.depth.empty(), !params.withDepth);
    RenderCounters unused;
    RenderCounters& count = counters ? *counters : unused;
    count = {};
    count.empty = true;
    frame.active = {};
    KDSWAP_CHECK(!params.fused || fused != nullptr);
    Plan p = params.fused ? planFused(*fused) : plan(params, tf, gradientOpacity);
    KDSWAP_CHECK_EQ(frame.color.size(), static_cast<std::size_t>(W) * H * 16);
    if (!p.draws) return;
    const CameraFrame& camera = p.camera;
    const Rect& rect = p.rect;
    const Box3d& box = p.box;
    ShaderVariant& variant = p.variant;
    variant.countSamples = countSamples;
    const VolumeStyle& st = params.style;
    const bool slicing = params.method == RenderMethod::Slice;
    std::vector<SliceVertex> vertices;
    if (slicing) {
        vertices = sliceTriangles(camera, r.index, box, params.sampleDistance, W, H, rect);
        if (vertices.empty() && !variant.capping) return;
    }
    const int w = rect.width(), h = rect.height();

    r.ensureFramebuffer(w, h, params.withDepth);
    glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(params.withDepth ? 2 : 1, buffers);
    glViewport(0, 0, w, h);
    glScissor(0, 0, w, h);
    glEnable(GL_SCISSOR_TEST);
    r.bindTextures();
    if (params.fused) r.fused.bind(kLayerUnit);
    if (countSamples) {
        const GLuint zero = 0;
        glBindBuffer(GL_ATOMIC_COUNTER_BUFFER, r.counterBuffer);
        glBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof zero, &zero);
        glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, r.counterBuffer);
    }
    if (frontTransmittance && !slicing && !params.fused && st.projection == Projection::Composite) {
        // The transmittance the bricks in front leave, per tile (node/occlusion.h).
        const int tx = (W + tileSize - 1) / tileSize, ty = (H + tileSize - 1) / tileSize;
        KDSWAP_CHECK_EQ(frontTransmittance->size(), static_cast<std::size_t>(tx) * ty);
        glActiveTexture(GL_TEXTURE0 + kFrontUnit);
        glBindTexture(GL_TEXTURE_2D, r.frontTexture);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, tx, ty, 0, GL_RED, GL_FLOAT,
                     frontTransmittance->data());
        glActiveTexture(GL_TEXTURE0);
        variant.front = true;
    }
    const auto uniforms = [&](Program& prog) {
        r.setUniforms(prog, params, camera, tf, gradientOpacity, rect, box);
        if (params.fused) r.fused.setUniforms(prog, *fused, kLayerUnit);
        if (variant.front)
            glProgramUniform1f(prog.id(), prog.location("tileSize"), static_cast<float>(tileSize));
    };

    const Projection proj = st.projection;
    if (!slicing) {
        // The proxy pass: where each pixel's ray enters the first occupied block and leaves
        // the last, so rays start and stop there and pixels that meet none cost one lookup.
        std::vector<ProxyVertex> proxy;
        if (params.emptySpaceSkipping && !params.fused &&
            proxyTriangles(camera, r.index,
                           r.cells.occupiedBlocks(r.occupancy, kProxyCells, 0.0, box), W, H, rect,
                           proxy)) {
            ShaderVariant pv;
            pv.proxyPass = true;
            Program& pp = r.programs.get(pv);
            glBindFramebuffer(GL_FRAMEBUFFER, r.proxyFbo);
            glDrawBuffers(2, buffers);
            const float enter[4] = {kNoDepth, 0.0f, 0.0f, 0.0f};
            const float leave[4] = {-kNoDepth, 0.0f, 0.0f, 0.0f};
            glClearBufferfv(GL_COLOR, 0, enter);
            glClearBufferfv(GL_COLOR, 1, leave);
            glEnable(GL_BLEND);
            glBlendEquationi(0, GL_MIN);
            glBlendEquationi(1, GL_MAX);
            glBlendFunci(0, GL_ONE, GL_ONE);
            glBlendFunci(1, GL_ONE, GL_ONE);
            glUseProgram(pp.id());
            glBindVertexArray(r.proxyVao);
            glBindBuffer(GL_ARRAY_BUFFER, r.proxyVbo);
            glBufferData(GL_ARRAY_BUFFER,
                         static_cast<GLsizeiptr>(proxy.size() * sizeof(ProxyVertex)), proxy.data(),
                         GL_STREAM_DRAW);
            glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(proxy.size()));
            glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
            glDrawBuffers(params.withDepth ? 2 : 1, buffers);
            glActiveTexture(GL_TEXTURE0 + kEnterUnit);
            glBindTexture(GL_TEXTURE_2D, r.enterTexture);
            glActiveTexture(GL_TEXTURE0 + kLeaveUnit);
            glBindTexture(GL_TEXTURE_2D, r.leaveTexture);
            glActiveTexture(GL_TEXTURE0);
            variant.proxy = true;
        }
        // One fragment a pixel writes every pixel of the rectangle: nothing to clear or blend.
        Program& prog = r.programs.get(variant);
        uniforms(prog);
        glDisable(GL_BLEND);
        glUseProgram(prog.id());
        glBindVertexArray(r.quadVao);
        glDrawArrays(GL_TRIANGLES, 0, 6);
        count.pixels = static_cast<long long>(w) * h;
    } else {
        // Back to front: over, C = Cs + (1 − αs)·Cd; mip and minip (stored as −v) blend with
        // max over a clear of −FLT_MAX, average adds; depth keeps the nearest.
        // Fused projections keep every volume's value in r, g and b.
        const float lowest = -std::numeric_limits<float>::max();
        const float low = proj == Projection::Mip || proj == Projection::Minip ? lowest : 0.0f;
        const float clear[4] = {low, params.fused ? low : 0.0f, params.fused ? low : 0.0f, 0.0f};
        const float far[4] = {kNoDepth, 0.0f, 0.0f, 0.0f};
        glClearBufferfv(GL_COLOR, 0, clear);
        if (params.withDepth) glClearBufferfv(GL_COLOR, 1, far);
        glEnable(GL_BLEND);
        if (proj == Projection::Composite) {
            glBlendEquationi(0, GL_FUNC_ADD);
            glBlendFunci(0, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        } else {
            glBlendEquationi(0, proj == Projection::Average ? GL_FUNC_ADD : GL_MAX);
            glBlendFunci(0, GL_ONE, GL_ONE);
        }
        glBlendEquationi(1, GL_MIN);
        glBlendFunci(1, GL_ONE, GL_ONE);
        if (!vertices.empty()) {
            Program& prog = r.programs.get(variant);
            uniforms(prog);
            glUseProgram(prog.id());
            glBindVertexArray(r.sliceVao);
            glBindBuffer(GL_ARRAY_BUFFER, r.sliceVbo);
            glBufferData(GL_ARRAY_BUFFER,
                         static_cast<GLsizeiptr>(vertices.size() * sizeof(SliceVertex)),
                         vertices.data(), GL_STREAM_DRAW);
            glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));
        }
        if (variant.capping) {
            ShaderVariant capVariant = variant;
            capVariant.capPass = true;
            Program& prog = r.programs.get(capVariant);
            uniforms(prog);
            glUseProgram(prog.id());
            glBindVertexArray(r.quadVao);
            glDrawArrays(GL_TRIANGLES, 0, 6);
        }
        count.pixels = static_cast<long long>(vertices.size() / 3);  // triangles
    }

    // Read back the rectangle straight into the frame: FBO row j is frame row y0 + j.
    const std::size_t at = static_cast<std::size_t>(rect.y0) * W + rect.x0;
    glPixelStorei(GL_PACK_ROW_LENGTH, W);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, frame.color.data() + at * 16);
    if (params.withDepth) {
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, frame.depth.data() + at);
    }
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    glDisable(GL_SCISSOR_TEST);
    if (countSamples) {
        GLuint n = 0;
        glGetBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof n, &n);
        count.samples = n;
    }
    checkGl("brick render");
    if (slicing && (proj == Projection::Mip || proj == Projection::Minip)) {
        // The compositor's encoding: empty pixels all zero, minip's value back to +v (fused:
        // every volume's).
        const int values = params.fused ? 3 : 1;
        for (int y = rect.y0; y < rect.y1; ++y) {
            float* px = reinterpret_cast<float*>(frame.color.data()) +
                        (static_cast<std::size_t>(y) * W + rect.x0) * 4;
            for (int x = 0; x < w; ++x, px += 4) {
                if (!(px[3] > 0.0f))
                    px[0] = px[1] = px[2] = px[3] = 0.0f;
                else if (proj == Projection::Minip)
                    for (int c = 0; c < values; ++c) px[c] = -px[c];
            }
        }
    }
    frame.active = rect;
    count.empty = false;
}

}  // namespace kdswap::node
