// The k-d tree over the voxel grid. Every rank builds the same tree from the global dims and
// the render-rank count, with no communication, for any count n ≥ 1: a node of n ranks
// splits its longest axis (ties: lowest axis) into ⌊n/2⌋ and ⌈n/2⌉ ranks, with the plane
// placed in proportion to those counts. The leaves own disjoint voxel ranges that cover the
// grid exactly; leaf i belongs to render rank i.
//
// Visibility order is the front-to-back traversal that visits, at each split, the child on
// the eye's side first. It is exact for orthographic and perspective cameras: the cells are
// convex and separated by the split planes.
#pragma once

#include <utility>
#include <vector>

#include "src/box.h"
#include "src/camera.h"

namespace kdswap {

struct Brick {
    int owner = 0;  // render rank
    Box3i owned;    // voxels this brick owns
    Box3i ghosted;  // owned plus ghost voxels, clamped to the grid
    // The continuous index-space region this brick draws: voxel boundaries halfway between
    // voxel centres, clamped to [0, dims−1]. Adjacent bricks share their faces exactly.
    Box3d ownedIndexRegion;
};

class KdTree {
  public:
    // Throws kdswap::Error when the grid is too small to give every rank at least one voxel.
    KdTree(glm::ivec3 dims, int leafCount);

    int leafCount() const { return static_cast<int>(leaves_.size()); }
    glm::ivec3 dims() const { return dims_; }
    // Leaf i, with ghosts of `ghost` voxels on each side (clamped to the grid).
    Brick brick(int leaf, int ghost) const;
    const Box3i& leafBox(int leaf) const { return leaves_[leaf]; }

    // Leaves front to back for `camera`, in world coordinates given by worldFromIndex
    // (origin + index·spacing).
    std::vector<int> visibilityOrder(const CameraFrame& camera, glm::dvec3 origin,
                                     glm::dvec3 spacing) const;

    // Pairs of sibling leaves on the deepest level: there are exactly n − 2^⌊log2 n⌋ of them,
    // and folding each pair into one leaves a power-of-two count. Each pair is adjacent in
    // every visibility order.
    std::vector<std::pair<int, int>> deepestSiblingPairs() const;

  private:
    struct Node {
        Box3i box;
        int axis = -1;  // -1 for a leaf
        int split = 0;  // voxel index: left child owns [lo, split), right [split, hi)
        int left = -1;  // node indices
        int right = -1;
        int leaf = -1;  // leaf index for leaves
        int depth = 0;
    };
    int build(const Box3i& box, int firstLeaf, int count, int depth);

    glm::ivec3 dims_{0};
    std::vector<Node> nodes_;
    std::vector<Box3i> leaves_;
};

}  // namespace kdswap
