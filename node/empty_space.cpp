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
    // Membership is a product of one condition an axis, whose bounds on c grow with p, so cell
    // c's texels along axis a are one run [first[a][c], last[a][c]]. The ranges are then taken one
    // axis at a time (min and max are exact, so in any order): each texel read once a row for
    // the ≤ 2 cells of x it counts for, rather than once for each of up to 8 cells.
    std::vector<int> first[3], last[3];
    for (int a = 0; a < 3; ++a) {
        first[a].assign(static_cast<std::size_t>(cells_[a]), d[a]);
        last[a].assign(static_cast<std::size_t>(cells_[a]), -1);
        for (int p = 0; p < d[a]; ++p)
            for (int c = std::max(firstCell(p), 0); c <= std::min((p + 1) / kCell, cells_[a] - 1);
                 ++c) {
                first[a][c] = std::min(first[a][c], p);
                last[a][c] = std::max(last[a][c], p);
            }
    }
    const glm::ivec3 n = cells_;
    const glm::vec2 none(inf, -inf);
    const auto widen = [](glm::vec2& r, glm::vec2 v) {
        r.x = std::min(r.x, v.x);
        r.y = std::max(r.y, v.y);
    };
    // Along x: (z, y, cx).
    std::vector<glm::vec2> alongX(static_cast<std::size_t>(d.z) * d.y * n.x, none);
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y) {
            const std::size_t row = static_cast<std::size_t>(z) * d.y + y;
            const float* values = brick.values.data() + row * d.x;
            glm::vec2* out = alongX.data() + row * n.x;
            for (int cx = 0; cx < n.x; ++cx) {
                glm::vec2 r = none;
                for (int x = first[0][cx]; x <= last[0][cx]; ++x)
                    if (std::isfinite(values[x])) widen(r, glm::vec2(values[x]));
                out[cx] = r;
            }
        }
    // Along y: (z, cy, cx).
    std::vector<glm::vec2> alongY(static_cast<std::size_t>(d.z) * n.y * n.x, none);
    for (int z = 0; z < d.z; ++z)
        for (int cy = 0; cy < n.y; ++cy) {
            glm::vec2* out = alongY.data() + (static_cast<std::size_t>(z) * n.y + cy) * n.x;
            for (int y = first[1][cy]; y <= last[1][cy]; ++y) {
                const glm::vec2* in = alongX.data() + (static_cast<std::size_t>(z) * d.y + y) * n.x;
                for (int cx = 0; cx < n.x; ++cx) widen(out[cx], in[cx]);
            }
        }
    // Along z: the cells.
    for (int cz = 0; cz < n.z; ++cz)
        for (int z = first[2][cz]; z <= last[2][cz]; ++z)
            for (int cy = 0; cy < n.y; ++cy) {
                glm::vec2* out = ranges_.data() + (static_cast<std::size_t>(cz) * n.y + cy) * n.x;
                const glm::vec2* in =
                    alongY.data() + (static_cast<std::size_t>(z) * n.y + cy) * n.x;
                for (int cx = 0; cx < n.x; ++cx) widen(out[cx], in[cx]);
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
