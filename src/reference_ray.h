// The ray geometry of the CPU reference renderer (src/reference_render.cpp): a ray against a
// box and against the clipping. Written apart from the shaders' on purpose. Internal to the
// reference.
#pragma once

#include <algorithm>
#include <glm/glm.hpp>
#include <limits>
#include <utility>

#include "src/box.h"
#include "src/render_style.h"

namespace kdswap::reference {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool insideClosed(const Box3d& box, const glm::dvec3& p) {
    return p.x >= box.lo.x && p.y >= box.lo.y && p.z >= box.lo.z && p.x <= box.hi.x &&
           p.y <= box.hi.y && p.z <= box.hi.z;
}

// The interval [t0, t1] where p(t) = a + t·b lies in the box (slab method), empty when
// t0 > t1; `entryNormal` is the outward normal of the face the ray enters through.
inline void clipRay(const Box3d& box, const glm::dvec3& a, const glm::dvec3& b, double* t0,
                    double* t1, glm::dvec3* entryNormal = nullptr) {
    double lo = -kInf, hi = kInf;
    glm::dvec3 normal(0.0);
    for (int axis = 0; axis < 3; ++axis) {
        if (b[axis] == 0.0) {
            if (a[axis] < box.lo[axis] || a[axis] > box.hi[axis]) {
                *t0 = 1.0;
                *t1 = 0.0;
                return;
            }
            continue;
        }
        double ta = (box.lo[axis] - a[axis]) / b[axis];
        double tb = (box.hi[axis] - a[axis]) / b[axis];
        glm::dvec3 n(0.0);
        n[axis] = b[axis] > 0.0 ? -1.0 : 1.0;  // the face met first faces the ray
        if (ta > tb) std::swap(ta, tb);
        if (ta > lo) lo = ta, normal = n;
        hi = std::min(hi, tb);
    }
    *t0 = lo;
    *t1 = hi;
    if (entryNormal) *entryNormal = normal;
}

// The kept region of the clipping along a ray: [in, out], with the outward normal of the
// surface entered at `in` (zero when the ray starts inside every plane and the box).
struct KeptInterval {
    double in = -kInf, out = kInf;
    glm::dvec3 entryNormal{0.0};
};

inline KeptInterval keptInterval(const Clipping& clip, const glm::dvec3& a, const glm::dvec3& b) {
    KeptInterval k;
    for (int i = 0; i < clip.planeCount; ++i) {
        const ClipPlane& pl = clip.planes[i];
        // (a + t·b − o)·n ≥ 0  ⇔  d0 + t·d1 ≥ 0.
        const double d0 = glm::dot(a - pl.point, pl.normal), d1 = glm::dot(b, pl.normal);
        if (d1 == 0.0) {
            if (d0 < 0.0) k.in = kInf, k.out = -kInf;
            continue;
        }
        const double t = -d0 / d1;
        if (d1 > 0.0) {
            if (t > k.in) k.in = t, k.entryNormal = -pl.normal;
        } else {
            k.out = std::min(k.out, t);
        }
    }
    if (clip.box) {
        double t0, t1;
        glm::dvec3 n;
        clipRay(clip.boxWorld, a, b, &t0, &t1, &n);
        if (t0 > k.in) k.in = t0, k.entryNormal = n;
        k.out = std::min(k.out, t1);
    }
    return k;
}

inline bool kept(const Clipping& clip, const glm::dvec3& p) {
    for (int i = 0; i < clip.planeCount; ++i)
        if (glm::dot(p - clip.planes[i].point, clip.planes[i].normal) < 0.0) return false;
    return !clip.box || insideClosed(clip.boxWorld, p);
}

}  // namespace kdswap::reference
