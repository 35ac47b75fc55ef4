// Empty-space skipping without GL, against brute force: each macro cell's range holds every
// texel a sample inside the cell can touch (its 8 trilinear corners, and a texel of slack
// either way); a cell left unoccupied contributes exactly nothing — every sample in it
// classifies to zero opacity and every pre-integrated segment between two of its samples is
// zero, with the one-bin widening — and holds no isovalue; occupiedBox and occupiedBlocks cover
// every occupied cell; NaN texels are ignored.
#include "node/empty_space.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "src/preintegration.h"

namespace kdswap::node {
namespace {

constexpr int kCell = EmptySpaceGrid::kCell;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A brick of `dims` texels at index positions lo + j·step (texture domain [lo, hi]).
struct TestBrick {
    ResampledBrick brick;
    glm::dvec3 step;

    float at(glm::ivec3 p) const {
        const glm::ivec3 d = brick.dims;
        return brick.values[(static_cast<std::size_t>(p.z) * d.y + p.y) * d.x + p.x];
    }
    // Texel coordinate of index position q.
    glm::dvec3 texel(const glm::dvec3& q) const { return (q - brick.indexDomain.lo) / step; }
};

template <typename F>
TestBrick makeBrick(glm::ivec3 dims, glm::dvec3 lo, glm::dvec3 step, F value) {
    TestBrick t;
    t.step = step;
    t.brick.dims = dims;
    t.brick.indexDomain = {lo, lo + glm::dvec3(dims - 1) * step};
    t.brick.ownedIndexRegion = t.brick.indexDomain;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) t.brick.values.push_back(value(glm::ivec3(x, y, z)));
    return t;
}

// Rising along x from 0.05 to 0.95, with ripples of ±0.03 and noise of ±0.02, and NaN for
// z ≥ 20 (the last z layer of cells has no finite texel: it spans texels 23..29 with the slack;
// the one before it is mixed). The x cells span about [0, 0.51], [0.31, 0.87], [0.67, 1].
TestBrick fieldBrick() {
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> noise(-0.02f, 0.02f);
    return makeBrick({21, 17, 30}, {3.0, -1.0, 10.0}, {0.5, 1.0, 0.75}, [&](glm::ivec3 p) {
        const float n = noise(rng);
        if (p.z >= 20) return kNaN;
        return static_cast<float>(0.05 + 0.9 * p.x / 20.0 +
                                  0.03 * std::sin(0.3 * p.y + 0.2 * p.z)) +
               n;
    });
}

// Opacity only for values in [0.55, 0.65].
TransferFunction bandTf() {
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i) {
        const double x = static_cast<double>(i) / (TransferFunction::kTableSize - 1);
        table[i] = glm::vec4(0.8f, 0.5f, 0.2f, x >= 0.55 && x <= 0.65 ? 0.7f : 0.0f);
    }
    return TransferFunction(0.0, 1.0, table);
}

std::size_t cellIndex(const EmptySpaceGrid& g, glm::ivec3 c) {
    return (static_cast<std::size_t>(c.z) * g.cells().y + c.y) * g.cells().x + c.x;
}

// Index-space box of cell c, cut at the texture domain's far side.
Box3d cellBox(const EmptySpaceGrid& g, const TestBrick& t, glm::ivec3 c) {
    Box3d b{g.origin() + glm::dvec3(c) * g.size(), g.origin() + glm::dvec3(c + 1) * g.size()};
    b.hi = glm::min(b.hi, t.brick.indexDomain.hi);
    return b;
}

// A random index position inside cell c.
glm::dvec3 samplePoint(std::mt19937& rng, const Box3d& b) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    return b.lo + glm::dvec3(unit(rng), unit(rng), unit(rng)) * (b.hi - b.lo);
}

// The trilinear value at index position q (clamp to edge); NaN if a corner is NaN.
float trilinear(const TestBrick& t, const glm::dvec3& q) {
    const glm::ivec3 d = t.brick.dims;
    const glm::dvec3 u = glm::clamp(t.texel(q), glm::dvec3(0.0), glm::dvec3(d - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(u)), glm::max(d - 2, glm::ivec3(0)));
    const glm::dvec3 f = u - glm::dvec3(i0);
    double v = 0.0;
    for (int k = 0; k < 8; ++k) {
        const glm::ivec3 o(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        const glm::ivec3 p = glm::min(i0 + o, d - 1);
        const double w =
            (o.x ? f.x : 1.0 - f.x) * (o.y ? f.y : 1.0 - f.y) * (o.z ? f.z : 1.0 - f.z);
        v += w * t.at(p);
    }
    return static_cast<float>(v);
}

// Brute force: can the transfer function give opacity for some value in [lo, hi]? Every
// table entry position and a dense scan (the lookup is linear between entries, so its
// largest value over an interval sits at an entry or at an end).
bool anyOpacity(const TransferFunction& tf, double lo, double hi) {
    if (tf.lookup(lo).a > 0.0f || tf.lookup(hi).a > 0.0f) return true;
    const int n = TransferFunction::kTableSize;
    for (int i = 0; i < n; ++i) {
        const double x = tf.rangeMin() + i * (tf.rangeMax() - tf.rangeMin()) / (n - 1);
        if (x > lo && x < hi && tf.table()[i].a > 0.0f) return true;
    }
    return false;
}

TEST(EmptySpace, GridShapeFollowsTheTexture) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    // ⌈(d − 1)/8⌉ cells: texel intervals, 8 to a cell.
    EXPECT_EQ(g.cells(), glm::ivec3(3, 2, 4));
    EXPECT_EQ(g.cellCount(), 24u);
    EXPECT_EQ(g.origin(), t.brick.indexDomain.lo);
    EXPECT_EQ(g.size(), 8.0 * t.step);
    // A single-texel axis still has a cell.
    const TestBrick flat =
        makeBrick({5, 1, 3}, glm::dvec3(0.0), glm::dvec3(1.0), [](glm::ivec3) { return 0.5f; });
    EXPECT_EQ(EmptySpaceGrid(flat.brick).cells(), glm::ivec3(1, 1, 1));
}

TEST(EmptySpace, CellRangesHoldEveryTexelASampleCanTouch) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    const glm::ivec3 d = t.brick.dims;
    std::mt19937 rng(1);
    for (int cz = 0; cz < g.cells().z; ++cz)
        for (int cy = 0; cy < g.cells().y; ++cy)
            for (int cx = 0; cx < g.cells().x; ++cx) {
                const glm::ivec3 c(cx, cy, cz);
                const glm::vec2 r = g.ranges()[cellIndex(g, c)];
                // The documented rule: texels 8c − 1 … 8(c + 1) + 1 (clamped), finite ones.
                float lo = std::numeric_limits<float>::infinity(), hi = -lo;
                const glm::ivec3 a = glm::max(kCell * c - 1, glm::ivec3(0));
                const glm::ivec3 b = glm::min(kCell * (c + 1) + 1, d - 1);
                for (int z = a.z; z <= b.z; ++z)
                    for (int y = a.y; y <= b.y; ++y)
                        for (int x = a.x; x <= b.x; ++x) {
                            const float v = t.at({x, y, z});
                            if (!std::isfinite(v)) continue;
                            lo = std::min(lo, v), hi = std::max(hi, v);
                        }
                EXPECT_EQ(r.x, lo) << "cell " << cx << "," << cy << "," << cz;
                EXPECT_EQ(r.y, hi) << "cell " << cx << "," << cy << "," << cz;
                // Random samples in the cell: their 8 trilinear corners, and the texels one
                // further either way (rounded texture coordinates), are inside the range.
                const Box3d box = cellBox(g, t, c);
                for (int s = 0; s < 200; ++s) {
                    const glm::dvec3 u = t.texel(samplePoint(rng, box));
                    const glm::ivec3 i0(glm::floor(u));
                    for (int z = i0.z - 1; z <= i0.z + 2; ++z)
                        for (int y = i0.y - 1; y <= i0.y + 2; ++y)
                            for (int x = i0.x - 1; x <= i0.x + 2; ++x) {
                                const glm::ivec3 p =
                                    glm::clamp(glm::ivec3(x, y, z), glm::ivec3(0), d - 1);
                                const float v = t.at(p);
                                if (!std::isfinite(v)) continue;
                                ASSERT_GE(v, r.x) << "texel " << p.x << "," << p.y << "," << p.z;
                                ASSERT_LE(v, r.y) << "texel " << p.x << "," << p.y << "," << p.z;
                            }
                }
            }
}

TEST(EmptySpace, NanTexelsAreIgnored) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    // The last z layer of cells has no finite texel: an empty range, not finite, never
    // occupied (even by a transfer function that is opaque everywhere).
    const TransferFunction opaque(
        0.0, 1.0, std::vector<glm::vec4>(TransferFunction::kTableSize, glm::vec4(1.0f)));
    const std::vector<std::uint8_t> occ = g.occupancy(opaque, 0.0, nullptr, 0);
    const std::vector<std::uint8_t> finite = g.finiteCells();
    for (int cy = 0; cy < g.cells().y; ++cy)
        for (int cx = 0; cx < g.cells().x; ++cx)
            for (int cz = 0; cz < g.cells().z; ++cz) {
                const std::size_t i = cellIndex(g, {cx, cy, cz});
                const bool empty = cz == 3;
                EXPECT_EQ(g.ranges()[i].x <= g.ranges()[i].y, !empty);
                EXPECT_EQ(finite[i], empty ? 0 : 1);
                EXPECT_EQ(occ[i], empty ? 0 : 1);
                if (empty) {
                    EXPECT_EQ(g.ranges()[i].x, std::numeric_limits<float>::infinity());
                    EXPECT_EQ(g.ranges()[i].y, -std::numeric_limits<float>::infinity());
                } else {
                    EXPECT_TRUE(std::isfinite(g.ranges()[i].x) && std::isfinite(g.ranges()[i].y));
                }
            }
    // One NaN among constant texels leaves the constant's range.
    const TestBrick one = makeBrick({9, 9, 9}, glm::dvec3(0.0), glm::dvec3(1.0), [](glm::ivec3 p) {
        return p == glm::ivec3(4, 4, 4) ? kNaN : 0.2f;
    });
    const EmptySpaceGrid g1(one.brick);
    ASSERT_EQ(g1.cellCount(), 1u);
    EXPECT_EQ(g1.ranges()[0], glm::vec2(0.2f));
}

TEST(EmptySpace, UnoccupiedCellsContributeNothing) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    const TransferFunction tf = bandTf();
    const double bin = (tf.rangeMax() - tf.rangeMin()) / (PreintegrationTable::kSize - 1);
    const PreintegrationTable pre(tf, 1.0, 1.0);
    std::mt19937 rng(2);
    for (double widen : {0.0, bin}) {
        const std::vector<std::uint8_t> occ = g.occupancy(tf, widen, nullptr, 0);
        int occupied = 0, empty = 0;
        for (int cz = 0; cz < g.cells().z; ++cz)
            for (int cy = 0; cy < g.cells().y; ++cy)
                for (int cx = 0; cx < g.cells().x; ++cx) {
                    const glm::ivec3 c(cx, cy, cz);
                    const glm::vec2 r = g.ranges()[cellIndex(g, c)];
                    const bool finite = r.x <= r.y;
                    const bool want = finite && anyOpacity(tf, r.x - widen, r.y + widen);
                    ASSERT_EQ(occ[cellIndex(g, c)] != 0, want)
                        << "cell " << cx << "," << cy << "," << cz << " range " << r.x << ".."
                        << r.y << " widen " << widen;
                    occupied += want, empty += finite && !want;
                    if (want) continue;
                    // Nothing in it shows: post-classified samples, and (widened) every
                    // pre-integrated segment between two of its samples.
                    const Box3d box = cellBox(g, t, c);
                    for (int s = 0; s < 100; ++s) {
                        const float v1 = trilinear(t, samplePoint(rng, box));
                        const float v2 = trilinear(t, samplePoint(rng, box));
                        if (!std::isfinite(v1) || !std::isfinite(v2)) continue;
                        ASSERT_EQ(tf.lookup(v1).a, 0.0f) << v1;
                        if (widen > 0.0) {
                            ASSERT_EQ(pre.lookup(v1, v2), glm::vec4(0.0f)) << v1 << " " << v2;
                        }
                    }
                }
        // The field crosses the band somewhere and misses it elsewhere: both kinds exist.
        EXPECT_GT(occupied, 0);
        EXPECT_GT(empty, 0);
    }
}

TEST(EmptySpace, WideningReachesOneBinFurther) {
    // A constant 0.5492, just below the band: post-classification blends transfer-function
    // entries 561 and 562 (0.5484, 0.5494: both zero), but a pre-integrated lookup blends table
    // bins 140 and 141 (0.5490, 0.5529: the segment at 0.5529 is in the band), so only the
    // cell widened by one bin is occupied.
    const TransferFunction tf = bandTf();
    const double bin = 1.0 / (PreintegrationTable::kSize - 1);
    const float v = 0.5492f;
    const TestBrick t =
        makeBrick({9, 9, 9}, glm::dvec3(0.0), glm::dvec3(1.0), [&](glm::ivec3) { return v; });
    const EmptySpaceGrid g(t.brick);
    EXPECT_EQ(tf.lookup(v).a, 0.0f);
    EXPECT_GT(PreintegrationTable(tf, 1.0, 1.0).lookup(v, v).a, 0.0f);  // why it must be
    EXPECT_EQ(g.occupancy(tf, 0.0, nullptr, 0)[0], 0);
    EXPECT_EQ(g.occupancy(tf, bin, nullptr, 0)[0], 1);
    // Two bins below the band, even the widened cell is empty.
    const float far = static_cast<float>(0.55 - 2.0 * bin);
    const TestBrick t2 =
        makeBrick({9, 9, 9}, glm::dvec3(0.0), glm::dvec3(1.0), [&](glm::ivec3) { return far; });
    EXPECT_EQ(EmptySpaceGrid(t2.brick).occupancy(tf, bin, nullptr, 0)[0], 0);
}

TEST(EmptySpace, IsovaluesOccupyTheCellsWhoseRangeHoldsThem) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    const TransferFunction clear(
        0.0, 1.0, std::vector<glm::vec4>(TransferFunction::kTableSize, glm::vec4(0.0f)));
    const float isos[2] = {0.2f, 0.6f};  // in the first x cells, not the last
    const std::vector<std::uint8_t> occ = g.occupancy(clear, 0.01, isos, 2);
    std::mt19937 rng(3);
    int occupied = 0, empty = 0;
    for (int cz = 0; cz < g.cells().z; ++cz)
        for (int cy = 0; cy < g.cells().y; ++cy)
            for (int cx = 0; cx < g.cells().x; ++cx) {
                const glm::ivec3 c(cx, cy, cz);
                const glm::vec2 r = g.ranges()[cellIndex(g, c)];
                const bool want =
                    (isos[0] >= r.x && isos[0] <= r.y) || (isos[1] >= r.x && isos[1] <= r.y);
                ASSERT_EQ(occ[cellIndex(g, c)] != 0, want)
                    << "cell " << cx << "," << cy << "," << cz;
                occupied += want, empty += !want;
                if (want) continue;
                // No two samples of an unoccupied cell straddle an isovalue.
                const Box3d box = cellBox(g, t, c);
                for (int s = 0; s < 100; ++s) {
                    const float v1 = trilinear(t, samplePoint(rng, box));
                    const float v2 = trilinear(t, samplePoint(rng, box));
                    if (!std::isfinite(v1) || !std::isfinite(v2)) continue;
                    for (float iso : isos) ASSERT_FALSE((v1 - iso) * (v2 - iso) < 0.0f) << iso;
                }
            }
    EXPECT_GT(occupied, 0);
    EXPECT_GT(empty, 0);
    // And the same transfer function with no isovalues occupies nothing.
    const std::vector<std::uint8_t> none = g.occupancy(clear, 0.01, nullptr, 0);
    EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
}

bool inside(const Box3d& inner, const Box3d& outer) {
    return glm::all(glm::greaterThanEqual(inner.lo, outer.lo)) &&
           glm::all(glm::lessThanEqual(inner.hi, outer.hi));
}

TEST(EmptySpace, OccupiedBoxAndBlocksCoverEveryOccupiedCell) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    const TransferFunction tf = bandTf();
    const std::vector<std::uint8_t> occ = g.occupancy(tf, 0.0, nullptr, 0);
    // Owned: the domain less a margin, so that the intersection matters.
    Box3d owned = t.brick.indexDomain;
    owned.lo += 0.7;
    owned.hi -= 1.3;
    const Box3d box = g.occupiedBox(occ, owned);
    ASSERT_TRUE(box.lo.x <= box.hi.x && box.lo.y <= box.hi.y && box.lo.z <= box.hi.z);
    EXPECT_TRUE(inside(box, owned));
    // Tight: the hull of the occupied cells, cut to owned.
    Box3d hull{glm::dvec3(std::numeric_limits<double>::infinity()),
               glm::dvec3(-std::numeric_limits<double>::infinity())};
    for (int cz = 0; cz < g.cells().z; ++cz)
        for (int cy = 0; cy < g.cells().y; ++cy)
            for (int cx = 0; cx < g.cells().x; ++cx) {
                if (!occ[cellIndex(g, {cx, cy, cz})]) continue;
                const glm::ivec3 c(cx, cy, cz);
                const Box3d cb{g.origin() + glm::dvec3(c) * g.size(),
                               g.origin() + glm::dvec3(c + 1) * g.size()};
                hull.lo = glm::min(hull.lo, cb.lo), hull.hi = glm::max(hull.hi, cb.hi);
                Box3d cut{glm::max(cb.lo, owned.lo), glm::min(cb.hi, owned.hi)};
                if (cut.lo.x < cut.hi.x && cut.lo.y < cut.hi.y && cut.lo.z < cut.hi.z) {
                    EXPECT_TRUE(inside(cut, box)) << "cell " << cx << "," << cy << "," << cz;
                }
            }
    EXPECT_EQ(box.lo, glm::max(hull.lo, owned.lo));
    EXPECT_EQ(box.hi, glm::min(hull.hi, owned.hi));

    // Blocks of 2³ cells grown by 0.5 and clipped: every occupied cell (grown, clipped) lies in
    // one block; every block holds an occupied cell; all inside the clip box.
    const double grow = 0.5;
    for (int blockCells : {1, 2, 3}) {
        const std::vector<Box3d> blocks = g.occupiedBlocks(occ, blockCells, grow, owned);
        const glm::ivec3 nb = (g.cells() + blockCells - 1) / blockCells;
        EXPECT_LE(static_cast<int>(blocks.size()), nb.x * nb.y * nb.z);
        for (const Box3d& b : blocks) {
            EXPECT_TRUE(inside(b, owned));
            EXPECT_TRUE(b.lo.x < b.hi.x && b.lo.y < b.hi.y && b.lo.z < b.hi.z);
            bool holds = false;
            for (int cz = 0; cz < g.cells().z && !holds; ++cz)
                for (int cy = 0; cy < g.cells().y && !holds; ++cy)
                    for (int cx = 0; cx < g.cells().x && !holds; ++cx) {
                        const glm::ivec3 c(cx, cy, cz);
                        const glm::dvec3 mid = g.origin() + (glm::dvec3(c) + 0.5) * g.size();
                        holds = occ[cellIndex(g, c)] &&
                                inside({glm::max(mid, owned.lo), glm::min(mid, owned.hi)}, b);
                    }
            EXPECT_TRUE(holds) << "a block with no occupied cell";
        }
        for (int cz = 0; cz < g.cells().z; ++cz)
            for (int cy = 0; cy < g.cells().y; ++cy)
                for (int cx = 0; cx < g.cells().x; ++cx) {
                    if (!occ[cellIndex(g, {cx, cy, cz})]) continue;
                    const glm::ivec3 c(cx, cy, cz);
                    Box3d cb{g.origin() + glm::dvec3(c) * g.size() - grow,
                             g.origin() + glm::dvec3(c + 1) * g.size() + grow};
                    cb.lo = glm::max(cb.lo, owned.lo), cb.hi = glm::min(cb.hi, owned.hi);
                    if (!(cb.lo.x < cb.hi.x && cb.lo.y < cb.hi.y && cb.lo.z < cb.hi.z)) continue;
                    const bool covered = std::any_of(blocks.begin(), blocks.end(),
                                                     [&](const Box3d& b) { return inside(cb, b); });
                    EXPECT_TRUE(covered) << "occupied cell " << cx << "," << cy << "," << cz
                                         << " dropped (blocks of " << blockCells << ")";
                }
    }
}

TEST(EmptySpace, NothingOccupiedGivesAnEmptyBoxAndNoBlocks) {
    const TestBrick t = fieldBrick();
    const EmptySpaceGrid g(t.brick);
    const std::vector<std::uint8_t> none(g.cellCount(), 0);
    const Box3d box = g.occupiedBox(none, t.brick.indexDomain);
    EXPECT_TRUE(box.lo.x > box.hi.x || box.lo.y > box.hi.y || box.lo.z > box.hi.z);
    EXPECT_TRUE(g.occupiedBlocks(none, 2, 0.5, t.brick.indexDomain).empty());
    // A clip box away from the one occupied cell drops its block.
    std::vector<std::uint8_t> one(g.cellCount(), 0);
    one[0] = 1;
    EXPECT_EQ(g.occupiedBlocks(one, 1, 0.0, t.brick.indexDomain).size(), 1u);
    const Box3d far{t.brick.indexDomain.hi - 1.0, t.brick.indexDomain.hi};
    EXPECT_TRUE(g.occupiedBlocks(one, 1, 0.0, far).empty());
}

}  // namespace
}  // namespace kdswap::node
