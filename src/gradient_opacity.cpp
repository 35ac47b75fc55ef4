// Gradient-opacity tables: from opacity points over |∇f|, from the shipped presets, and the
// lookup every renderer and reference shares the convention of (linear, clamped).
#include "src/gradient_opacity.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"
#include "src/parse.h"

namespace kdswap {

float GradientOpacity::lookup(double gradient) const {
    KDSWAP_CHECK_EQ(static_cast<int>(table.size()), kTableSize);
    const double s = std::clamp(gradient / max * (kTableSize - 1), 0.0, kTableSize - 1.0);
    const int i = std::min(static_cast<int>(s), kTableSize - 2);
    const float f = static_cast<float>(s - i);
    return table[i] * (1.0f - f) + table[i + 1] * f;
}

GradientOpacity makeGradientOpacity(const std::vector<OpacityPoint>& points) {
    KDSWAP_CHECK(!points.empty());
    GradientOpacity g;
    g.max = points.back().x > 0.0 ? points.back().x : 1.0;
    g.table.resize(GradientOpacity::kTableSize);
    for (int i = 0; i < GradientOpacity::kTableSize; ++i) {
        const double x = g.max * i / (GradientOpacity::kTableSize - 1);
        g.table[i] = static_cast<float>(evaluateOpacity(points, x));
    }
    return g;
}

void validateGradientPoints(const std::vector<OpacityPoint>& points, const std::string& what) {
    for (const OpacityPoint& p : points)
        if (p.x < 0.0)
            throw Error(fmt(what, ": Points: |gradient| ", p.x, " is negative; expected ≥ 0"));
}

GradientOpacity readGradientOpacity(const std::string& spec, double scale,
                                    const std::string& what) {
    if (!(scale > 0.0) || !std::isfinite(scale))
        throw Error(fmt(what, " ", spec, ": the transfer function's range gives no ",
                        "gradient scale; expected a file with explicit Points"));
    if (spec == "ramp") return makeGradientOpacity({{0.0, 0.0, 0.5, 0.0}, {scale, 1.0, 0.5, 0.0}});
    if (spec == "step")
        return makeGradientOpacity({{0.0, 0.0, 0.5, 0.0},
                                    {0.25 * scale, 0.0, 0.5, 0.0},
                                    {0.25 * scale, 1.0, 0.5, 0.0},
                                    {scale, 1.0, 0.5, 0.0}});
    if (isPresetName(spec))
        throw Error(
            fmt(what, " '", spec, "': unknown preset; expected 'ramp', 'step' or a JSON file"));
    const std::vector<OpacityPoint> points = readOpacityPoints(spec);
    validateGradientPoints(points, spec);
    return makeGradientOpacity(points);
}

}  // namespace kdswap
