// Classifying composited projection values (see projection.h).
#include "src/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "src/log.h"

namespace kdswap {

glm::vec4 classifyProjected(Projection projection, const glm::vec4& raw,
                            const TransferFunction& tf) {
    if (projection == Projection::Composite) return raw;
    if (!(raw.a > 0.0f)) return glm::vec4(0.0f);
    const double v = projection == Projection::Average ? double(raw.r) / raw.g : raw.r;
    const glm::vec4 c = tf.lookup(v);
    return glm::vec4(glm::vec3(c) * c.a, c.a);
}

void classifyProjected(Projection projection, glm::vec4* pixels, std::size_t count,
                       const TransferFunction& tf) {
    if (projection == Projection::Composite) return;
    for (std::size_t i = 0; i < count; ++i)
        pixels[i] = classifyProjected(projection, pixels[i], tf);
}

namespace {

// A weight table over [lo, hi] at v, interpolated between entries as the renderer's texture.
float weightAt(const std::vector<float>& table, double lo, double hi, double v) {
    const double s = (v - lo) / (hi - lo) * static_cast<double>(table.size() - 1);
    if (!(s > 0.0)) return table.front();
    if (s >= static_cast<double>(table.size() - 1)) return table.back();
    const auto i = static_cast<std::size_t>(s);
    const float f = static_cast<float>(s - static_cast<double>(i));
    return table[i] * (1.0f - f) + table[i + 1] * f;
}

}  // namespace

void classifyFusedProjected(const FrameMessage& m, glm::vec4* pixels, std::size_t count) {
    const RenderParams& p = m.params;
    const Projection proj = p.layers[0].style.projection;
    KDSWAP_CHECK(p.fused);
    KDSWAP_CHECK(proj != Projection::Composite);
    KDSWAP_CHECK(p.volumeCount >= 1 && p.volumeCount <= 3);
    KDSWAP_CHECK_EQ(static_cast<int>(m.layerTables.size()), p.volumeCount);
    std::vector<std::optional<TransferFunction>> tfs(static_cast<std::size_t>(p.volumeCount));
    for (int i = 0; i < p.volumeCount; ++i)
        if (!p.layers[i].label)
            tfs[static_cast<std::size_t>(i)].emplace(p.layers[i].tfRangeMin, p.layers[i].tfRangeMax,
                                                     m.layerTables[static_cast<std::size_t>(i)]);
    const float none = std::numeric_limits<float>::max();
    for (std::size_t n = 0; n < count; ++n) {
        glm::vec4& px = pixels[n];
        if (!(px.a > 0.0f)) {
            px = glm::vec4(0.0f);
            continue;
        }
        // Each volume's projected value; NaN where it had none.
        double value[3];
        for (int i = 0; i < p.volumeCount; ++i) {
            const float raw = px[i];
            value[i] = proj == Projection::Average ? double(raw) / px.a
                       : std::abs(raw) == none     ? std::nan("")
                                                   : double(raw);
        }
        glm::dvec3 sumC(0.0), bestC(0.0);
        double sumA = 0.0, transmit = 1.0, best = 0.0;
        for (int i = 0; i < p.volumeCount; ++i) {
            const VolumeLayer& layer = p.layers[i];
            if (!layer.visible || !std::isfinite(value[i])) continue;
            glm::dvec4 e(0.0);
            if (layer.label) {
                const auto& table = m.layerTables[static_cast<std::size_t>(i)];
                const double label = std::floor(value[i] + 0.5);
                if (label >= 0.0 && label < static_cast<double>(table.size()))
                    e = glm::dvec4(table[static_cast<std::size_t>(label)]);
            } else {
                e = glm::dvec4(tfs[static_cast<std::size_t>(i)]->lookup(value[i]));
            }
            if (layer.weightBy >= 0) {
                const double w = value[layer.weightBy];
                e.a *= std::isfinite(w) ? weightAt(m.weightTables[static_cast<std::size_t>(i)],
                                                   layer.weightMin, layer.weightMax, w)
                                        : 0.0;
            }
            if (!(e.a > 0.0)) continue;
            glm::dvec3 c(e);
            if (p.fusion == Fusion::Channels) {
                glm::dvec3 channel(0.0);
                channel[i] = std::max({c.r, c.g, c.b});
                c = channel;
            }
            if (p.fusion == Fusion::Priority) {
                if (e.a > best) best = e.a, bestC = c;
                continue;
            }
            sumC += e.a * c;
            sumA += e.a;
            transmit *= 1.0 - e.a;
        }
        double alpha = 1.0 - transmit;
        glm::dvec3 colour = sumA > 0.0 ? sumC / sumA : glm::dvec3(0.0);
        if (p.fusion == Fusion::Priority) alpha = best, colour = bestC;
        px = glm::vec4(glm::vec3(colour * alpha), static_cast<float>(alpha));
    }
}

}  // namespace kdswap
