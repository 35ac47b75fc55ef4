// Building the pre-integration table (contract in preintegration.h).
#include "src/preintegration.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "src/log.h"

namespace kdswap {

PreintegrationTable::PreintegrationTable(const TransferFunction& tf, double length,
                                         double unitDistance)
    : rangeMin_(tf.rangeMin()), rangeMax_(tf.rangeMax()) {
    KDSWAP_CHECK(length > 0.0 && unitDistance > 0.0);
    constexpr int n = kSize;
    const double step = (rangeMax_ - rangeMin_) / (n - 1);
    table_.assign(static_cast<std::size_t>(n) * n, glm::vec4(0.0f));
    // The transfer function at the sub-segment values. Each entry's opacity is corrected for a
    // sub-segment once per sub-segment count (45 counts × 1024 entries: the only pow calls),
    // and interpolated between entries as its colour is (preintegration.h).
    const std::vector<glm::vec4>& entries = tf.table();
    const int entryCount = static_cast<int>(entries.size());
    const double entryScale = (entryCount - 1) / (rangeMax_ - rangeMin_);
    constexpr int kMinSubs = 4, kMaxSubs = 48;
    std::vector<float> corrected(static_cast<std::size_t>(kMaxSubs + 1) * entryCount, 0.0f);
    for (int subs = kMinSubs; subs <= kMaxSubs; ++subs) {
        const double exponent = length / (subs * unitDistance);
        float* row = &corrected[static_cast<std::size_t>(subs) * entryCount];
        for (int e = 0; e < entryCount; ++e) {
            const double alpha = std::min(double(entries[e].a), 1.0);
            // α_m = 1 − (1 − α)^(length/(n·u)); exactly 0 where α is.
            row[e] = alpha > 0.0 ? static_cast<float>(1.0 - std::pow(1.0 - alpha, exponent)) : 0.0f;
        }
    }
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const double sf = rangeMin_ + i * step, sb = rangeMin_ + j * step;
            // Sub-segments: about two per table bin crossed (each bin spans 4 entries of the
            // 1024-entry transfer function), at least 4, at most 48.
            const int subs = std::clamp(2 * std::abs(j - i) + 4, kMinSubs, kMaxSubs);
            const float* row = &corrected[static_cast<std::size_t>(subs) * entryCount];
            double cr = 0.0, cg = 0.0, cb = 0.0, a = 0.0;
            for (int m = 0; m < subs; ++m) {
                const double s = sf + (m + 0.5) / subs * (sb - sf);
                // TransferFunction::lookup, inlined on the table (linear between entries).
                const double e = std::clamp((s - rangeMin_) * entryScale, 0.0, entryCount - 1.0);
                const int e0 = std::min(static_cast<int>(e), entryCount - 2);
                const float f = static_cast<float>(e - e0);
                const float am = row[e0] * (1.0f - f) + row[e0 + 1] * f;
                if (!(am > 0.0f)) continue;
                const glm::vec4 c = entries[e0] * (1.0f - f) + entries[e0 + 1] * f;
                const double w = (1.0 - a) * am;
                cr += w * c.r, cg += w * c.g, cb += w * c.b;
                a += w;
            }
            table_[static_cast<std::size_t>(j) * n + i] =
                glm::vec4(static_cast<float>(cr), static_cast<float>(cg), static_cast<float>(cb),
                          static_cast<float>(a));
        }
    }
}

glm::vec4 PreintegrationTable::lookup(double front, double back) const {
    KDSWAP_CHECK(!table_.empty());
    constexpr int n = kSize;
    const double scale = (n - 1) / (rangeMax_ - rangeMin_);
    const double u = std::clamp((front - rangeMin_) * scale, 0.0, n - 1.0);
    const double v = std::clamp((back - rangeMin_) * scale, 0.0, n - 1.0);
    const int i = std::min(static_cast<int>(u), n - 2), j = std::min(static_cast<int>(v), n - 2);
    const float fu = static_cast<float>(u - i), fv = static_cast<float>(v - j);
    const auto at = [&](int x, int y) { return table_[static_cast<std::size_t>(y) * n + x]; };
    return (at(i, j) * (1.0f - fu) + at(i + 1, j) * fu) * (1.0f - fv) +
           (at(i, j + 1) * (1.0f - fu) + at(i + 1, j + 1) * fu) * fv;
}

}  // namespace kdswap
