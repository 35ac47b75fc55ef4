// The brick renderer's per-frame tables of its own (pre-integration, occupancy) and the
// frame's uniforms (see renderer_state.h).
#include <cmath>
#include <limits>
#include <utility>

#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "src/log.h"
#include "src/preintegration.h"

namespace kdswap::node {

void VolumeRenderer::Impl::updatePreintegration(const RenderParams& params,
                                                const TransferFunction& tf) {
    const double length = params.sampleDistance, unit = params.opacityUnitDistance;
    std::uint64_t key = hashBytes(tf.table().data(), tf.table().size() * sizeof(glm::vec4));
    const double range[2] = {tf.rangeMin(), tf.rangeMax()};
    key = hashBytes(range, sizeof range, key);
    key = hashBytes(&unit, sizeof unit, hashBytes(&length, sizeof length, key));
    if (key == preintKey) return;
    // Segments of the step, and of half of it for curved segments.
    constexpr int m = PreintegrationTable::kSize;
    const std::pair<double, std::pair<int, GLuint>> tables[] = {
        {length, {kPreintUnit, preintTexture}},
        {0.5 * length, {kPreintHalfUnit, preintHalfTexture}}};
    for (const auto& [l, unitTexture] : tables) {
        const PreintegrationTable table(tf, l, unit);
        glActiveTexture(GL_TEXTURE0 + kScratchUnit);
        glBindTexture(GL_TEXTURE_2D, unitTexture.second);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, m, m, 0, GL_RGBA, GL_FLOAT,
                     table.table().data());
    }
    preintKey = key;
    checkGl("pre-integration tables");
}

void VolumeRenderer::Impl::updateOccupancy(const RenderParams& params,
                                           const std::vector<LayerTables>& tables, double widen) {
    if (!layers.updateOccupancy(params, tables, widen)) return;
    const glm::ivec3 c = layers.cells().cells();
    glActiveTexture(GL_TEXTURE0 + kScratchUnit);
    glBindTexture(GL_TEXTURE_3D, occupancyTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, c.x, c.y, c.z, 0, GL_RED, GL_UNSIGNED_BYTE,
                 layers.occupancy().data());
    glActiveTexture(GL_TEXTURE0);
    checkGl("occupancy");
}

void VolumeRenderer::Impl::setUniforms(Program& prog, const RenderParams& params,
                                       const std::vector<LayerTables>& tables,
                                       const CameraFrame& frame, const Rect& rect,
                                       const Box3d& rayBox) {
    const GLuint id = prog.id();
    const auto u1f = [&](const char* name, double v) {
        glProgramUniform1f(id, prog.location(name), static_cast<float>(v));
    };
    const auto u2f = [&](const char* name, double a, double b) {
        glProgramUniform2f(id, prog.location(name), static_cast<float>(a), static_cast<float>(b));
    };
    const auto u3f = [&](const char* name, const glm::vec3& v) {
        glProgramUniform3f(id, prog.location(name), v.x, v.y, v.z);
    };
    const auto u1i = [&](const char* name, int v) {
        glProgramUniform1i(id, prog.location(name), v);
    };
    const int W = params.width, H = params.height;
    const glm::dvec3 s = index.spacing;

    u1i("preint", kPreintUnit);
    u1i("preintHalf", kPreintHalfUnit);
    u1i("occupancy", kOccupancyUnit);
    u1i("cellRange", kCellRangeUnit);
    u1i("rayEnter", kEnterUnit);
    u1i("rayLeave", kLeaveUnit);
    u1i("frontTransmittance", kFrontUnit);
    u1f("pixelStride", 1.0);
    layers.setUniforms(prog, params, tables, kLayerUnit);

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

    u1f("alphaExponent", params.sampleDistance / params.opacityUnitDistance);
    // Pre-integration, of the one volume's table over its range.
    const double tfLo = params.layers[0].tfRangeMin, tfHi = params.layers[0].tfRangeMax;
    constexpr int m = PreintegrationTable::kSize;
    const double preScale = (m - 1) / ((tfHi - tfLo) * m);
    u2f("preMap", preScale, 0.5 / m - tfLo * preScale);
    u1f("preLinear", (tfHi - tfLo) / (m - 1));
    u1f("preCurve", kCurveBins * (tfHi - tfLo) / (m - 1));
    u1f("depthThreshold", params.depthThreshold);

    setClipUniforms(prog, params.clip);
    u3f("spacingSign",
        glm::vec3(s.x < 0 ? -1.0f : 1.0f, s.y < 0 ? -1.0f : 1.0f, s.z < 0 ? -1.0f : 1.0f));
    u1f("capGain", params.clip.capGain);

    u1f("ertThreshold", params.earlyTermination);
    u3f("rayLo", v3(rayBox.lo));
    u3f("rayHi", v3(rayBox.hi));
    const EmptySpaceGrid& cells = layers.cells();
    u3f("cellOrigin", v3(cells.origin()));
    u3f("cellSize", v3(cells.size()));
    const glm::ivec3 cc = cells.cells();
    glProgramUniform3i(id, prog.location("cellCount"), cc.x, cc.y, cc.z);
}

// The clip planes and box in the brick's index space.
void VolumeRenderer::Impl::setClipUniforms(Program& prog, const Clipping& c) {
    const GLuint id = prog.id();
    const glm::dvec3 s = index.spacing;
    const auto u3f = [&](const char* name, const glm::vec3& v) {
        glProgramUniform3f(id, prog.location(name), v.x, v.y, v.z);
    };
    // Clipping in index space: (p − o)·n ≥ 0 with p = origin + q·s is
    // q·(s·n) + (origin − o)·n ≥ 0.
    if (c.planeCount > 0) {
        glm::vec4 planes[kMaxClipPlanes];
        glm::vec3 normals[kMaxClipPlanes];
        for (int i = 0; i < c.planeCount; ++i) {
            const ClipPlane& pl = c.planes[i];
            planes[i] = glm::vec4(v3(s * pl.normal),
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
}

}  // namespace kdswap::node
