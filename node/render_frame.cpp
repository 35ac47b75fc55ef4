// A brick's frame: the proxy pass, the ray-casting quad or the slices and caps, the read-back
// into the compositor's frame; and the occlusion pass's corner rays (see volume_renderer.h).
#include <algorithm>
#include <limits>

#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "node/slicing.h"
#include "src/log.h"

namespace kdswap::node {
namespace {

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

// The compositor's encoding of a sliced projection: empty pixels all zero, minip's value back
// to +v (`values`: how many channels hold one, 3 for fused volumes).
void encodeProjection(comp::Frame& frame, const Rect& rect, int W, Projection proj, int values) {
    for (int y = rect.y0; y < rect.y1; ++y) {
        float* px = reinterpret_cast<float*>(frame.color.data()) +
                    (static_cast<std::size_t>(y) * W + rect.x0) * 4;
        for (int x = 0; x < rect.width(); ++x, px += 4) {
            if (!(px[3] > 0.0f))
                px[0] = px[1] = px[2] = px[3] = 0.0f;
            else if (proj == Projection::Minip)
                for (int c = 0; c < values; ++c) px[c] = -px[c];
        }
    }
}

// The slices back to front, then the caps, into the bound framebuffer.
template <class State, class Uniforms>
void drawSlices(State& r, const ShaderVariant& variant, const Uniforms& uniforms,
                const std::vector<SliceVertex>& vertices, Projection proj, bool fused,
                bool withDepth) {
    // Back to front: over, C = Cs + (1 − αs)·Cd; mip and minip (stored as −v) blend with
    // max over a clear of −FLT_MAX, average adds; depth keeps the nearest.
    // Fused projections keep every volume's value in r, g and b.
    const float lowest = -std::numeric_limits<float>::max();
    const float low = proj == Projection::Mip || proj == Projection::Minip ? lowest : 0.0f;
    const float clear[4] = {low, fused ? low : 0.0f, fused ? low : 0.0f, 0.0f};
    const float far[4] = {kNoDepth, 0.0f, 0.0f, 0.0f};
    glClearBufferfv(GL_COLOR, 0, clear);
    if (withDepth) glClearBufferfv(GL_COLOR, 1, far);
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
}

}  // namespace

bool VolumeRenderer::Impl::proxyPass(const CameraFrame& camera, const Box3d& box, int W, int H,
                                     const Rect& rect, bool withDepth) {
    std::vector<ProxyVertex> proxy;
    if (!proxyTriangles(camera, index,
                        layers.cells().occupiedBlocks(layers.occupancy(), kProxyCells, 0.0, box), W,
                        H, rect, proxy))
        return false;
    const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    ShaderVariant pv;
    pv.proxyPass = true;
    Program& pp = programs.get(pv);
    glBindFramebuffer(GL_FRAMEBUFFER, proxyFbo);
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
    glBindVertexArray(proxyVao);
    glBindBuffer(GL_ARRAY_BUFFER, proxyVbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(proxy.size() * sizeof(ProxyVertex)),
                 proxy.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(proxy.size()));
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glDrawBuffers(withDepth ? 2 : 1, buffers);
    glActiveTexture(GL_TEXTURE0 + kEnterUnit);
    glBindTexture(GL_TEXTURE_2D, enterTexture);
    glActiveTexture(GL_TEXTURE0 + kLeaveUnit);
    glBindTexture(GL_TEXTURE_2D, leaveTexture);
    glActiveTexture(GL_TEXTURE0);
    return true;
}

void VolumeRenderer::Impl::readBack(comp::Frame& frame, const Rect& rect, int W, bool withDepth) {
    // FBO row j is frame row y0 + j.
    const int w = rect.width(), h = rect.height();
    const std::size_t at = static_cast<std::size_t>(rect.y0) * W + rect.x0;
    glPixelStorei(GL_PACK_ROW_LENGTH, W);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, frame.color.data() + at * 16);
    if (withDepth) {
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, frame.depth.data() + at);
    }
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    glDisable(GL_SCISSOR_TEST);
}

namespace {

// One volume's tables, its layer taking their ranges.
RenderParams withRangesOf(const RenderParams& params, const TransferFunction& tf,
                          const GradientOpacity* go) {
    RenderParams p = params;
    p.layers[0].tfRangeMin = tf.rangeMin();
    p.layers[0].tfRangeMax = tf.rangeMax();
    if (go) p.layers[0].style.gradientOpacityMax = static_cast<float>(go->max);
    return p;
}

std::vector<LayerTables> tablesOf(const RenderParams& params, const TransferFunction& tf,
                                  const GradientOpacity* go) {
    LayerTables t;
    t.table = &tf.table();
    if (params.layers[0].style.gradientOpacity) {
        KDSWAP_CHECK(go != nullptr);
        KDSWAP_CHECK_EQ(static_cast<int>(go->table.size()), GradientOpacity::kTableSize);
        t.gradient = &go->table;
    }
    return {t};
}

}  // namespace

std::vector<float> VolumeRenderer::cornerOpacity(const RenderParams& params,
                                                 const TransferFunction& tf,
                                                 const GradientOpacity* gradientOpacity,
                                                 int tileSize) {
    return cornerOpacity(withRangesOf(params, tf, gradientOpacity),
                         tablesOf(params, tf, gradientOpacity), tileSize);
}

std::vector<float> VolumeRenderer::cornerOpacity(const RenderParams& params,
                                                 const std::vector<LayerTables>& tables,
                                                 int tileSize) {
    Impl& r = *impl_;
    KDSWAP_CHECK_GE(tileSize, 1);
    // The corners of tileGrid(): ⌈W/tileSize⌉ + 1 by ⌈H/tileSize⌉ + 1.
    const int cols = (params.width + tileSize - 1) / tileSize + 1;
    const int rows = (params.height + tileSize - 1) / tileSize + 1;
    std::vector<float> alpha(static_cast<std::size_t>(cols) * rows, 0.0f);
    Plan p = plan(params, tables);
    if (!p.draws || params.layers[0].style.projection != Projection::Composite) return alpha;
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
    v.strokes = false;  // the estimate is the volume's
    r.ensureFramebuffer(w, h, false);
    glBindFramebuffer(GL_FRAMEBUFFER, r.fbo);
    const GLenum buffer = GL_COLOR_ATTACHMENT0;
    glDrawBuffers(1, &buffer);
    glViewport(0, 0, w, h);
    glScissor(0, 0, w, h);
    glEnable(GL_SCISSOR_TEST);
    r.bindTextures();
    Program& prog = r.programs.get(v);
    r.setUniforms(prog, params, tables, p.camera, Rect{c0 * tileSize, r0 * tileSize, 0, 0}, p.box);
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
                            const std::vector<float>* frontTransmittance, int tileSize) {
    render(withRangesOf(params, tf, gradientOpacity), tablesOf(params, tf, gradientOpacity), frame,
           counters, countSamples, frontTransmittance, tileSize);
}

void VolumeRenderer::render(const RenderParams& params, const std::vector<LayerTables>& tables,
                            comp::Frame& frame, RenderCounters* counters, bool countSamples,
                            const std::vector<float>* frontTransmittance, int tileSize) {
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
    Plan p = plan(params, tables);
    KDSWAP_CHECK_EQ(frame.color.size(), static_cast<std::size_t>(W) * H * 16);
    if (!p.draws) return;
    const CameraFrame& camera = p.camera;
    const Rect& rect = p.rect;
    const Box3d& box = p.box;
    ShaderVariant& variant = p.variant;
    variant.countSamples = countSamples;
    const Projection proj = params.layers[0].style.projection;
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
    if (countSamples) {
        const GLuint zero = 0;
        glBindBuffer(GL_ATOMIC_COUNTER_BUFFER, r.counterBuffer);
        glBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof zero, &zero);
        glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, r.counterBuffer);
    }
    if (frontTransmittance && !slicing && proj == Projection::Composite) {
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
        r.setUniforms(prog, params, tables, camera, rect, box);
        if (variant.front)
            glProgramUniform1f(prog.id(), prog.location("tileSize"), static_cast<float>(tileSize));
    };

    if (!slicing) {
        // The proxy pass: where each pixel's ray enters the first occupied block and leaves
        // the last, so rays start and stop there and pixels that meet none cost one lookup.
        if (params.emptySpaceSkipping)
            variant.proxy = r.proxyPass(camera, box, W, H, rect, params.withDepth);
        // The stroke pass: the strokes' fragments into the pixels' lists, for the rays.
        if (variant.strokes) {
            if (!r.strokeLayer) r.strokeLayer = std::make_unique<StrokeLayer>();
            bool pencil = true;
            for (int i = 0; i < params.volumeCount; ++i)
                if (params.layers[i].style.strokes.count > 0) {
                    pencil = params.layers[i].style.strokes.pencil;
                    break;
                }
            ShaderVariant pass = variant;
            pass.strokes = false;
            pass.strokePass = true;
            pass.proxy = false;
            Program& prog = r.programs.get(pass);
            uniforms(prog);
            r.strokeLayer->draw(prog.id(), r.strokeTriangles(params, camera, rect), W, H, rect,
                                pencil);
            glProgramUniform1i(r.programs.get(variant).id(),
                               r.programs.get(variant).location("strokeRowLength"), w);
            if (!r.checkedStrokes) {
                // Once: pixels crossed by more strokes than they keep.
                const long long over = r.strokeLayer->overflowed(w, h);
                if (over > 0)
                    logWarning(fmt("strokes: ", over,
                                   " pixels of a brick are crossed by more "
                                   "than ",
                                   StrokeLayer::kSlotsPerPixel,
                                   " stroke fragments and keep the first ones (fewer or thinner "
                                   "strokes avoid it)"));
                r.checkedStrokes = true;
            }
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
        drawSlices(r, variant, uniforms, vertices, proj, params.fused, params.withDepth);
        count.pixels = static_cast<long long>(vertices.size() / 3);  // triangles
    }

    r.readBack(frame, rect, W, params.withDepth);
    if (countSamples) {
        GLuint n = 0;
        glGetBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof n, &n);
        count.samples = n;
    }
    checkGl("brick render");
    if (slicing && (proj == Projection::Mip || proj == Projection::Minip))
        encodeProjection(frame, rect, W, proj, params.fused ? 3 : 1);
    frame.active = rect;
    count.empty = false;
}

}  // namespace kdswap::node
