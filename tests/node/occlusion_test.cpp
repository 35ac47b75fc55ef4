// The occlusion pass's arithmetic without GL: a tile's opacity is the smallest of its four
// corners rounded down to 1/255 (never more than the corners saw), and the transmittance in
// front of a rank is the product of (1 − α) over the ranks before it in visibility order —
// which is not rank order.
#include "node/occlusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace kdswap::node {
namespace {

TEST(Occlusion, TileGridCoversTheImage) {
    const TileGrid g = tileGrid(100, 37, 8);
    EXPECT_EQ(g.tileSize, 8);
    EXPECT_EQ(g.tilesX, 13);  // ⌈100/8⌉
    EXPECT_EQ(g.tilesY, 5);   // ⌈37/8⌉
    EXPECT_EQ(g.cornersX(), 14);
    EXPECT_EQ(g.cornersY(), 6);
    const TileGrid exact = tileGrid(64, 16, 8);
    EXPECT_EQ(exact.tilesX, 8);
    EXPECT_EQ(exact.tilesY, 2);
    const TileGrid tiny = tileGrid(1, 1, 8);
    EXPECT_EQ(tiny.tilesX * tiny.tilesY, 1);
}

TEST(Occlusion, TileOpacityIsTheSmallestCornerRoundedDown) {
    const TileGrid g = tileGrid(45, 30, 8);  // 6 × 4 tiles, 7 × 5 corners
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<float> corners(static_cast<std::size_t>(g.cornersX()) * g.cornersY());
    for (float& c : corners) c = unit(rng);
    // Exact values and the ends: 0, 1, k/255 (as floats), values past [0, 1].
    corners[0] = 0.0f;
    corners[1] = 1.0f;
    corners[2] = 1.5f;
    corners[3] = -0.25f;
    corners[8] = static_cast<float>(51.0 / 255.0);
    std::fill(corners.begin() + 14, corners.begin() + 21, 1.0f);  // row 2 opaque
    std::fill(corners.begin() + 21, corners.begin() + 28, 1.0f);  // row 3 opaque
    const std::vector<std::uint8_t> out = tileOpacity(g, corners);
    ASSERT_EQ(out.size(), static_cast<std::size_t>(g.tilesX) * g.tilesY);
    const auto at = [&](int i, int j) {
        return corners[static_cast<std::size_t>(j) * g.cornersX() + i];
    };
    for (int j = 0; j < g.tilesY; ++j)
        for (int i = 0; i < g.tilesX; ++i) {
            const double a = std::min({at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
            const double want = std::clamp(std::floor(255.0 * a), 0.0, 255.0);
            const std::uint8_t got = out[static_cast<std::size_t>(j) * g.tilesX + i];
            EXPECT_EQ(got, want) << "tile " << i << "," << j << " min corner " << a;
            EXPECT_LE(got / 255.0, std::max(a, 0.0)) << "claims more than the corners saw";
        }
    EXPECT_EQ(out[0], 0);  // corner 0 is transparent
    // Tile (1, 2) has all four corners opaque (rows 2 and 3).
    EXPECT_EQ(out[2 * g.tilesX + 1], 255);
}

TEST(Occlusion, FrontTransmittanceFollowsTheVisibilityOrder) {
    const TileGrid g = tileGrid(24, 16, 8);  // 3 × 2 tiles
    const std::size_t n = 6;
    const std::vector<std::vector<std::uint8_t>> byRank = {{0, 51, 102, 255, 10, 200},    // rank 0
                                                           {255, 0, 128, 1, 20, 40},      // rank 1
                                                           {100, 100, 0, 50, 250, 128}};  // rank 2
    const std::vector<int> order = {2, 0, 1};  // rank 2 in front, then 0, then 1
    const auto trans = [&](int rank, std::size_t i) { return 1.0 - byRank[rank][i] / 255.0; };
    // Tolerance: float products of ≤ 2 factors in [0, 1]: a few units of 2⁻²⁴.
    const double eps = 4.0 / (1 << 24);
    const std::vector<float> front0 = frontTransmittance(g, byRank, order, 0);
    const std::vector<float> front1 = frontTransmittance(g, byRank, order, 1);
    const std::vector<float> front2 = frontTransmittance(g, byRank, order, 2);
    ASSERT_EQ(front0.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(front0[i], 1.0f) << "the front rank sees nothing in front";
        EXPECT_NEAR(front1[i], trans(2, i), eps) << i;
        EXPECT_NEAR(front2[i], trans(2, i) * trans(0, i), eps) << i;
    }
    // Not rank order: position 1 is rank 0, whose front is rank 2 (rank order would give 1 for
    // rank 0); the last rank's front excludes itself (tile 0: rank 1 is opaque, yet its front
    // lets 1 − 100/255 through).
    EXPECT_NE(front1[0], 1.0f);
    EXPECT_NEAR(front2[0], trans(2, 0), eps);
    EXPECT_GT(front2[0], 0.5f);
    // An opaque tile in front leaves nothing.
    EXPECT_EQ(frontTransmittance(g, byRank, {0, 1, 2}, 1)[3], 0.0f);
}

}  // namespace
}  // namespace kdswap::node
