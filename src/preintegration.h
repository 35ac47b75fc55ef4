// Pre-integrated classification (Engel, Kraus and Ertl, "High-quality pre-integrated volume
// rendering", 2001): the colour and opacity of a ray segment of `length` world units along which
// the value runs linearly from s_f (front) to s_b (back), integrated through the transfer
// function once per (s_f, s_b) pair into a kSize × kSize table, so that a renderer classifies
// each segment with one lookup and thin features of the transfer function that fall between
// two samples are not missed (the "wood grain" of post-classification at a coarse step).
//
// Entry (i, j) is the segment from x_i to x_j, x_i = min + i·(max − min)/(kSize − 1) over the
// transfer function's range: front to back over n sub-segments (midpoint rule, n from 4 up to
// 48 as |j − i| grows), each classified as α_m = the sub-segment opacity 1 − (1 − α_e)^(length/
// (n·u)) of the transfer function's entries e around s_m, interpolated between them as the
// colour rgb(s_m) is; C += (1 − A)·rgb(s_m)·α_m, A += (1 − A)·α_m. (Correcting the entries and
// then interpolating, rather than the reverse, costs one pow per entry and sub-segment count
// instead of one per sub-segment: 46 k instead of 3 M; the two differ by the correction's
// curvature over one entry, ≤ e(1 − e)·Δα²/(8(1 − α)²) for exponent e < 1 and an entry step
// Δα.) The result is premultiplied (C, A). A segment whose value range the table maps to zero
// opacity has exactly zero opacity (the empty-space skip relies on it).
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/transfer_function.h"

namespace kdswap {

class PreintegrationTable {
  public:
    static constexpr int kSize = 256;

    PreintegrationTable() = default;
    // `length` and `unitDistance` > 0 (world units).
    PreintegrationTable(const TransferFunction& tf, double length, double unitDistance);

    double rangeMin() const { return rangeMin_; }
    double rangeMax() const { return rangeMax_; }
    // kSize² premultiplied (C, α), front value fastest: entry (i, j) at [j·kSize + i].
    const std::vector<glm::vec4>& table() const { return table_; }
    // Bilinear between entries, clamped at the ends: what a linearly filtered 2D texture
    // of the table returns.
    glm::vec4 lookup(double front, double back) const;

  private:
    double rangeMin_ = 0.0;
    double rangeMax_ = 1.0;
    std::vector<glm::vec4> table_;
};

}  // namespace kdswap
