// The brick renderer's per-frame tables (transfer function, pre-integration, gradient opacity,
// occupancy) and its uniforms (see renderer_state.h).
#include <cmath>
#include <limits>
#include <utility>

#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "node/style_uniforms.h"
#include "src/log.h"
#include "src/preintegration.h"

namespace kdswap::node {

// The per-frame tables, uploaded or rebuilt only when they changed.
void VolumeRenderer::Impl::updateTables(const RenderParams& params, const TransferFunction& tf,
                                        const GradientOpacity* go) {
    constexpr int n = TransferFunction::kTableSize;
    const std::uint64_t h = hashBytes(tf.table().data(), n * sizeof(glm::vec4),
                                      hashBytes(&params.layers[0].tfRangeMin, 2 * sizeof(double)));
    if (h != tfHash) {
        glActiveTexture(GL_TEXTURE0 + kTransferUnit);
        glBindTexture(GL_TEXTURE_1D, tfTexture);
        glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, n, 0, GL_RGBA, GL_FLOAT, tf.table().data());
        tfHash = h;
    }
    if (params.classification == Classification::Pre &&
        params.layers[0].style.projection == Projection::Composite) {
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
    if (params.layers[0].style.gradientOpacity) {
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

// The cells the frame's classification can show, uploaded when they changed.
void VolumeRenderer::Impl::updateOccupancy(const RenderParams& params, const TransferFunction& tf,
                                           double widen) {
    const VolumeStyle& st = params.layers[0].style;
    std::uint64_t key = hashBytes(&widen, sizeof widen, tfHash);
    key = hashBytes(&st.projection, sizeof st.projection, key);
    float isos[kMaxIsosurfaces] = {};
    const int isoCount = st.projection == Projection::Composite ? st.isoCount : 0;
    for (int i = 0; i < isoCount; ++i) isos[i] = st.iso[i].value;
    key = hashBytes(isos, sizeof isos, hashBytes(&isoCount, sizeof isoCount, key));
    if (key == occupancyKey) return;
    fusedOccupancyKey = 0;
    occupancy = st.projection == Projection::Composite ? cells.occupancy(tf, widen, isos, isoCount)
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

void VolumeRenderer::Impl::setUniforms(Program& prog, const RenderParams& params,
                                       const CameraFrame& frame, const TransferFunction& tf,
                                       const GradientOpacity* go, const Rect& rect,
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
    const VolumeStyle& st = params.layers[0].style;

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

    u1f("gradientEpsilon", params.layers[0].gradientEpsilon);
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

    setClipUniforms(prog, params.clip);
    u3f("spacingSign",
        glm::vec3(s.x < 0 ? -1.0f : 1.0f, s.y < 0 ? -1.0f : 1.0f, s.z < 0 ? -1.0f : 1.0f));
    u1f("capGain", params.clip.capGain);

    u1f("ertThreshold", params.earlyTermination);
    u3f("rayLo", v3(rayBox.lo));
    u3f("rayHi", v3(rayBox.hi));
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
