// Macro-cell value ranges and per-frame occupancy (contract in empty_space.h).
#include "node/empty_space.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kdswap::node {

EmptySpaceGrid::EmptySpaceGrid(const ResampledBrick& brick) {
    const glm::ivec3 d = brick.dims;
    cells_ = glm::max((d - 1 + kCell - 1) / kCell, glm::ivec3(1));
    for (int a = 0; a < 3; ++a) {
        // Texel j sits at index position lo + j·step.
        const double step =
            d[a] > 1 ? (brick.indexDomain.hi[a] - brick.indexDomain.lo[a]) / (d[a] - 1) : 1.0;
        origin_[a] = brick.indexDomain.lo[a];
        size_[a] = kCell * step;
    }
    constexpr float inf = std::numeric_limits<float>::infinity();
    ranges_.assign(static_cast<std::size_t>(cells_.x) * cells_.y * cells_.z, glm::vec2(inf, -inf));
    // A sample in cell c lies between texels kCell·c and kCell·(c + 1) and interpolates up to
    // one more; with a texel of slack either way, texel p counts for the cells c with
    // kCell·c − 1 ≤ p ≤ kCell·(c + 1) + 1, i.e. ⌈(p − 1)/kCell⌉ − 1 ≤ c ≤ ⌊(p + 1)/kCell⌋.
    const auto firstCell = [](int p) {
        return p <= 1 ? 0 : (p - 1 + kCell - 1) / kCell - 1;  // ⌈(p − 1)/kCell⌉ − 1, ≥ 0
    };
    std::vector<int> c0[3], c1[3];
    for (int a = 0; a < 3; ++a)
        for (int p = 0; p < d[a]; ++p) {
            c0[a].push_back(std::max(firstCell(p), 0));
            c1[a].push_back(std::min((p + 1) / kCell, cells_[a] - 1));
        }
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y) {
            const float* row = brick.values.data() + (static_cast<std::size_t>(z) * d.y + y) * d.x;
            for (int x = 0; x < d.x; ++x) {
                const float v = row[x];
                if (!std::isfinite(v)) continue;
                for (int cz = c0[2][z]; cz <= c1[2][z]; ++cz)
                    for (int cy = c0[1][y]; cy <= c1[1][y]; ++cy)
                        for (int cx = c0[0][x]; cx <= c1[0][x]; ++cx) {
                            glm::vec2& r =
                                ranges_[(static_cast<std::size_t>(cz) * cells_.y + cy) * cells_.x +
                                        cx];
                            r.x = std::min(r.x, v);
                            r.y = std::max(r.y, v);
                        }
            }
        }
}

std::vector<std::uint8_t> EmptySpaceGrid::occupancy(const TransferFunction& tf, double widen,
                                                    const float* isoValues, int isoCount) const {
    std::vector<std::uint8_t> out(ranges_.size(), 0);
    for (std::size_t i = 0; i < ranges_.size(); ++i) {
        const glm::vec2 r = ranges_[i];
        if (!(r.x <= r.y)) continue;
        bool visible = tf.maxOpacity(r.x - widen, r.y + widen) > 0.0f;
        for (int k = 0; k < isoCount && !visible; ++k)
            visible = isoValues[k] >= r.x && isoValues[k] <= r.y;
        out[i] = visible ? 1 : 0;
    }
    return out;
}

std::vector<std::uint8_t> EmptySpaceGrid::finiteCells() const {
    std::vector<std::uint8_t> out(ranges_.size(), 0);
    for (std::size_t i = 0; i < ranges_.size(); ++i) out[i] = ranges_[i].x <= ranges_[i].y ? 1 : 0;
    return out;
}

Box3d EmptySpaceGrid::occupiedBox(const std::vector<std::uint8_t>& occupancy,
                                  const Box3d& owned) const {
    glm::ivec3 lo(std::numeric_limits<int>::max()), hi(-1);
    for (int cz = 0; cz < cells_.z; ++cz)
        for (int cy = 0; cy < cells_.y; ++cy)
            for (int cx = 0; cx < cells_.x; ++cx)
                if (occupancy[(static_cast<std::size_t>(cz) * cells_.y + cy) * cells_.x + cx]) {
                    lo = glm::min(lo, glm::ivec3(cx, cy, cz));
                    hi = glm::max(hi, glm::ivec3(cx, cy, cz));
                }
    if (hi.x < 0) return {glm::dvec3(1.0), glm::dvec3(0.0)};
    Box3d box;
    for (int a = 0; a < 3; ++a) {
        // A sample of an occupied cell lies in [origin + lo·size, origin + (hi + 1)·size].
        box.lo[a] = std::max(owned.lo[a], origin_[a] + lo[a] * size_[a]);
        box.hi[a] = std::min(owned.hi[a], origin_[a] + (hi[a] + 1) * size_[a]);
    }
    return box;
}

std::vector<Box3d> EmptySpaceGrid::occupiedBlocks(const std::vector<std::uint8_t>& occupancy,
                                                  int blockCells, double grow,
                                                  const Box3d& clip) const {
    std::vector<Box3d> out;
    const glm::ivec3 blocks = (cells_ + blockCells - 1) / blockCells;
    for (int bz = 0; bz < blocks.z; ++bz)
        for (int by = 0; by < blocks.y; ++by)
            for (int bx = 0; bx < blocks.x; ++bx) {
                const glm::ivec3 c0 = glm::ivec3(bx, by, bz) * blockCells;
                const glm::ivec3 c1 = glm::min(c0 + blockCells, cells_);
                bool any = false;
                for (int cz = c0.z; cz < c1.z && !any; ++cz)
                    for (int cy = c0.y; cy < c1.y && !any; ++cy)
                        for (int cx = c0.x; cx < c1.x && !any; ++cx)
                            any = occupancy[(static_cast<std::size_t>(cz) * cells_.y + cy) *
                                                cells_.x +
                                            cx] != 0;
                if (!any) continue;
                Box3d b{origin_ + glm::dvec3(c0) * size_ - grow,
                        origin_ + glm::dvec3(c1) * size_ + grow};
                b.lo = glm::max(b.lo, clip.lo);
                b.hi = glm::min(b.hi, clip.hi);
                if (b.lo.x < b.hi.x && b.lo.y < b.hi.y && b.lo.z < b.hi.z) out.push_back(b);
            }
    return out;
}

}  // namespace kdswap::node
