// The k-d tree partitions the grid exactly, and its visibility order puts the nearer of any
// two face-sharing bricks first, for random orthographic and perspective cameras.
#include "src/kd_tree.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "src/log.h"

namespace kdswap {
namespace {

TEST(KdTree, PartitionsTheGridExactly) {
    const std::vector<glm::ivec3> grids{{181, 217, 181}, {41, 41, 41}, {17, 3, 5}, {64, 64, 64}};
    for (const glm::ivec3 dims : grids) {
        for (int n = 1; n <= 17; ++n) {
            const KdTree tree(dims, n);
            std::vector<int> owner(static_cast<std::size_t>(dims.x) * dims.y * dims.z, -1);
            long long total = 0;
            for (int leaf = 0; leaf < n; ++leaf) {
                const Box3i b = tree.leafBox(leaf);
                ASSERT_FALSE(b.empty());
                total += b.voxelCount();
                for (int z = b.lo.z; z < b.hi.z; ++z)
                    for (int y = b.lo.y; y < b.hi.y; ++y)
                        for (int x = b.lo.x; x < b.hi.x; ++x) {
                            int& o = owner[(static_cast<std::size_t>(z) * dims.y + y) * dims.x + x];
                            ASSERT_EQ(o, -1) << "voxel owned twice, n=" << n;
                            o = leaf;
                        }
            }
            EXPECT_EQ(total, static_cast<long long>(dims.x) * dims.y * dims.z) << "n=" << n;
        }
    }
}

TEST(KdTree, RejectsGridsTooSmallForTheRankCount) {
    EXPECT_THROW(KdTree({2, 1, 1}, 3), Error);
    EXPECT_THROW(KdTree({0, 4, 4}, 1), Error);
}

TEST(KdTree, DeepestSiblingPairsFoldToAPowerOfTwo) {
    for (int n = 1; n <= 17; ++n) {
        const KdTree tree({97, 89, 101}, n);
        int p2 = 1;
        while (2 * p2 <= n) p2 *= 2;
        const auto pairs = tree.deepestSiblingPairs();
        EXPECT_EQ(static_cast<int>(pairs.size()), n - p2) << "n=" << n;
    }
}

bool shareFace(const Box3i& a, const Box3i& b, int* axis) {
    for (int ax = 0; ax < 3; ++ax) {
        if (a.hi[ax] != b.lo[ax] && b.hi[ax] != a.lo[ax]) continue;
        bool overlap = true;
        for (int o = 0; o < 3; ++o)
            if (o != ax && (a.hi[o] <= b.lo[o] || b.hi[o] <= a.lo[o])) overlap = false;
        if (overlap) {
            *axis = ax;
            return true;
        }
    }
    return false;
}

TEST(KdTree, VisibilityOrderPutsTheNearerNeighbourFirst) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const glm::ivec3 dims{60, 50, 40};
    const glm::dvec3 origin{-3.0, 1.0, 2.0}, spacing{0.5, 0.7, 1.1};
    for (int n = 2; n <= 17; ++n) {
        const KdTree tree(dims, n);
        for (int trial = 0; trial < 40; ++trial) {
            Camera cam;
            cam.parallelProjection = trial % 2 == 0;
            const glm::dvec3 center = origin + glm::dvec3(dims - 1) * spacing * 0.5;
            // Perspective eyes sometimes sit inside the volume.
            const double reach = trial % 4 == 1 ? 20.0 : 120.0;
            cam.position = center + reach * glm::dvec3(u(rng), u(rng), u(rng));
            cam.focalPoint = center + 5.0 * glm::dvec3(u(rng), u(rng), u(rng));
            cam.viewUp = glm::normalize(
                glm::cross(cam.focalPoint - cam.position, glm::dvec3(u(rng), u(rng), u(rng))));
            const CameraFrame frame = cameraFrame(cam, 1.0);
            const auto order = tree.visibilityOrder(frame, origin, spacing);
            ASSERT_EQ(static_cast<int>(order.size()), n);
            std::vector<int> position(n);
            for (int i = 0; i < n; ++i) position[order[i]] = i;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) {
                    int axis = -1;
                    if (a == b || !shareFace(tree.leafBox(a), tree.leafBox(b), &axis)) continue;
                    // a is below b on `axis`: the shared plane's world position.
                    if (tree.leafBox(a).hi[axis] != tree.leafBox(b).lo[axis]) continue;
                    const double plane =
                        origin[axis] + (tree.leafBox(b).lo[axis] - 0.5) * spacing[axis];
                    const bool aNearer =
                        frame.orthographic ? frame.forward[axis] > 0.0 : frame.eye[axis] < plane;
                    EXPECT_EQ(position[a] < position[b], aNearer)
                        << "n=" << n << " trial=" << trial << " leaves " << a << "," << b;
                }
        }
    }
}

}  // namespace
}  // namespace kdswap
