// Axis-aligned boxes: Box3i is a half-open range of voxel indices [lo, hi); Box3d is a closed
// box in world (or continuous index) coordinates.
#pragma once

#include <glm/glm.hpp>

namespace kdswap {

struct Box3i {
    glm::ivec3 lo{0};
    glm::ivec3 hi{0};

    glm::ivec3 extent() const { return hi - lo; }
    bool empty() const { return hi.x <= lo.x || hi.y <= lo.y || hi.z <= lo.z; }
    long long voxelCount() const {
        if (empty()) return 0;
        const glm::ivec3 e = extent();
        return static_cast<long long>(e.x) * e.y * e.z;
    }
    bool contains(glm::ivec3 p) const {
        return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x < hi.x && p.y < hi.y && p.z < hi.z;
    }
    Box3i intersect(const Box3i& o) const { return {glm::max(lo, o.lo), glm::min(hi, o.hi)}; }
    Box3i grown(int n) const { return {lo - n, hi + n}; }
    bool operator==(const Box3i& o) const { return lo == o.lo && hi == o.hi; }
};

struct Box3d {
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{0.0};

    glm::dvec3 extent() const { return hi - lo; }
    glm::dvec3 center() const { return 0.5 * (lo + hi); }
    glm::dvec3 corner(int i) const {
        return {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    }
};

}  // namespace kdswap
