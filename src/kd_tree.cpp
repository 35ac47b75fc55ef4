// Construction and traversal of the k-d tree over the voxel grid.
#include "src/kd_tree.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap {

KdTree::KdTree(glm::ivec3 dims, int leafCount) : dims_(dims) {
    if (leafCount < 1) throw Error(fmt("render rank count ", leafCount, ": expected at least 1"));
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw Error(fmt("volume dims ", dims.x, "x", dims.y, "x", dims.z, ": expected positive"));
    leaves_.resize(leafCount);
    build({glm::ivec3(0), dims}, 0, leafCount, 0);
}

int KdTree::build(const Box3i& box, int firstLeaf, int count, int depth) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    nodes_[index].box = box;
    nodes_[index].depth = depth;
    if (count == 1) {
        nodes_[index].leaf = firstLeaf;
        leaves_[firstLeaf] = box;
        return index;
    }
    const glm::ivec3 e = box.extent();
    int axis = 0;
    if (e.y > e[axis]) axis = 1;
    if (e.z > e[axis]) axis = 2;
    const int leftCount = count / 2;
    // The plane in proportion to the rank counts: round(extent · ⌊n/2⌋ / n) voxels go left.
    const int leftVoxels =
        static_cast<int>(std::lround(static_cast<double>(e[axis]) * leftCount / count));
    if (leftVoxels < 1 || e[axis] - leftVoxels < 1)
        throw Error(fmt("volume dims ", dims_.x, "x", dims_.y, "x", dims_.z, " are too small for ",
                        leaves_.size(), " render ranks: every rank needs at least one voxel"));
    Box3i left = box, right = box;
    left.hi[axis] = box.lo[axis] + leftVoxels;
    right.lo[axis] = left.hi[axis];
    nodes_[index].axis = axis;
    nodes_[index].split = left.hi[axis];
    const int l = build(left, firstLeaf, leftCount, depth + 1);
    const int r = build(right, firstLeaf + leftCount, count - leftCount, depth + 1);
    nodes_[index].left = l;
    nodes_[index].right = r;
    return index;
}

Brick KdTree::brick(int leaf, int ghost) const {
    KDSWAP_CHECK(leaf >= 0 && leaf < leafCount());
    Brick b;
    b.owner = leaf;
    b.owned = leaves_[leaf];
    b.ghosted = b.owned.grown(ghost).intersect({glm::ivec3(0), dims_});
    // Voxel boundaries sit halfway between voxel centres: [lo − ½, hi − ½], clamped to the
    // grid's continuous extent [0, dims − 1].
    const glm::dvec3 maxIndex(dims_ - 1);
    b.ownedIndexRegion.lo = glm::clamp(glm::dvec3(b.owned.lo) - 0.5, glm::dvec3(0.0), maxIndex);
    b.ownedIndexRegion.hi = glm::clamp(glm::dvec3(b.owned.hi) - 0.5, glm::dvec3(0.0), maxIndex);
    return b;
}

std::vector<int> KdTree::visibilityOrder(const CameraFrame& camera, glm::dvec3 origin,
                                         glm::dvec3 spacing) const {
    std::vector<int> order;
    order.reserve(leaves_.size());
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const Node& node = nodes_[stack.back()];
        stack.pop_back();
        if (node.leaf >= 0) {
            order.push_back(node.leaf);
            continue;
        }
        // The left child is in front when the eye is below the plane (perspective), or when
        // the view looks towards +axis (orthographic).
        bool leftFirst;
        if (camera.orthographic) {
            leftFirst = camera.forward[node.axis] * spacing[node.axis] >= 0.0;
        } else {
            const double plane = origin[node.axis] + (node.split - 0.5) * spacing[node.axis];
            leftFirst = (camera.eye[node.axis] < plane) == (spacing[node.axis] > 0.0);
        }
        // Push the back child first so the front child is visited first.
        stack.push_back(leftFirst ? node.right : node.left);
        stack.push_back(leftFirst ? node.left : node.right);
    }
    return order;
}

std::vector<std::pair<int, int>> KdTree::deepestSiblingPairs() const {
    int maxDepth = 0;
    for (const Node& n : nodes_) maxDepth = std::max(maxDepth, n.depth);
    std::vector<std::pair<int, int>> pairs;
    if (leaves_.size() < 2) return pairs;
    // A power-of-two count has all leaves on one level and needs no fold.
    const int n = leafCount();
    if ((n & (n - 1)) == 0) return pairs;
    for (const Node& node : nodes_) {
        if (node.leaf >= 0 || node.depth != maxDepth - 1) continue;
        const Node& l = nodes_[node.left];
        const Node& r = nodes_[node.right];
        if (l.leaf >= 0 && r.leaf >= 0) pairs.emplace_back(l.leaf, r.leaf);
    }
    return pairs;
}

}  // namespace kdswap
