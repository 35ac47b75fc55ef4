// Transfer-function tables: lookup with the same linear interpolation as the renderer's 1D
// texture, and range-maximum opacity queries (sparse table, O(1) per query) for skipping
// empty bricks. Building a table from a ParaView preset lives in transfer_function_io.cpp.
#include "src/transfer_function.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap {

TransferFunction::TransferFunction(double rangeMin, double rangeMax, std::vector<glm::vec4> table)
    : rangeMin_(rangeMin), rangeMax_(rangeMax), table_(std::move(table)) {
    KDSWAP_CHECK_EQ(static_cast<int>(table_.size()), kTableSize);
    KDSWAP_CHECK_LT(rangeMin_, rangeMax_);
    buildRangeMax();
}

void TransferFunction::buildRangeMax() {
    sparseMax_.clear();
    std::vector<float> level(table_.size());
    for (std::size_t i = 0; i < table_.size(); ++i) level[i] = table_[i].a;
    sparseMax_.push_back(level);
    for (std::size_t span = 1; 2 * span <= table_.size(); span *= 2) {
        const std::vector<float>& prev = sparseMax_.back();
        std::vector<float> next(table_.size() - 2 * span + 1);
        for (std::size_t i = 0; i < next.size(); ++i) next[i] = std::max(prev[i], prev[i + span]);
        sparseMax_.push_back(std::move(next));
    }
}

glm::vec4 TransferFunction::lookup(double v) const {
    // Entry i sits at value rangeMin + i·(rangeMax − rangeMin)/(N − 1).
    const double s = (v - rangeMin_) / (rangeMax_ - rangeMin_) * (kTableSize - 1);
    if (!(s > 0.0)) return table_.front();
    if (s >= kTableSize - 1) return table_.back();
    const int i = static_cast<int>(s);
    const float f = static_cast<float>(s - i);
    return table_[i] * (1.0f - f) + table_[i + 1] * f;
}

float TransferFunction::maxOpacity(double lo, double hi) const {
    if (table_.empty()) return 0.0f;
    if (hi < lo) std::swap(lo, hi);
    const double scale = (kTableSize - 1) / (rangeMax_ - rangeMin_);
    // Entries that bracket [lo, hi]: interpolation between entries never exceeds them.
    int a = static_cast<int>(std::floor((lo - rangeMin_) * scale));
    int b = static_cast<int>(std::ceil((hi - rangeMin_) * scale));
    a = std::clamp(a, 0, kTableSize - 1);
    b = std::clamp(b, 0, kTableSize - 1);
    const int len = b - a + 1;
    int k = 0;
    while ((2 << k) <= len) ++k;
    return std::max(sparseMax_[k][a], sparseMax_[k][b - (1 << k) + 1]);
}

}  // namespace kdswap
