// Trilinear velocity samples over a held region (see field_sampler.h).
#include "src/flow/field_sampler.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap {
namespace {

// Σ over the cell's 8 corners of Π_a (f_a or 1 − f_a)·value, as nested lerps in x, y, z; `step`
// is 0 along an axis one voxel thick.
template <class T, class At>
T lerp3(const At& at, glm::ivec3 lo, glm::ivec3 step, glm::dvec3 f) {
    T c[2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy) {
            const glm::ivec3 p = lo + glm::ivec3(0, dy * step.y, dz * step.z);
            const T a = at(p), b = at(p + glm::ivec3(step.x, 0, 0));
            c[dz][dy] = a + (b - a) * f.x;
        }
    const T y0 = c[0][0] + (c[0][1] - c[0][0]) * f.y;
    const T y1 = c[1][0] + (c[1][1] - c[1][0]) * f.y;
    return y0 + (y1 - y0) * f.z;
}

}  // namespace

FieldSampler::FieldSampler(const VolumeInfo& grid, std::vector<VolumeRegion> steps,
                           double stepDuration)
    : grid_(grid), steps_(std::move(steps)), stepDuration_(stepDuration) {
    KDSWAP_CHECK(!steps_.empty());
    KDSWAP_CHECK(stepDuration_ > 0.0);
    held_ = steps_[0].box;
    for (const VolumeRegion& r : steps_) {
        KDSWAP_CHECK_EQ(r.components, 3);
        KDSWAP_CHECK(r.box == held_);
    }
    worldFromIndex_ = grid_.worldFromIndexMatrix();
    indexFromWorld_ = glm::inverse(worldFromIndex_);
}

bool FieldSampler::cell(glm::dvec3 index, glm::ivec3* lo, glm::dvec3* f) const {
    for (int a = 0; a < 3; ++a) {
        const double top = grid_.dims[a] - 1;
        if (!(index[a] >= 0.0 && index[a] <= top)) return false;  // NaN is outside too
        // The last cell holds the grid's far face: floor would step past it.
        const int i =
            std::min(static_cast<int>(std::floor(index[a])), std::max(0, grid_.dims[a] - 2));
        (*lo)[a] = i;
        (*f)[a] = index[a] - i;
    }
    return true;
}

glm::dvec3 FieldSampler::trilinear(const VolumeRegion& r, glm::ivec3 lo, glm::dvec3 f) const {
    return lerp3<glm::dvec3>([&](glm::ivec3 p) { return r.vectorAt(p); }, lo,
                             glm::min(glm::ivec3(1), grid_.dims - 1), f);
}

SampleStatus FieldSampler::velocity(glm::dvec3 world, double t, glm::dvec3* v) const {
    glm::ivec3 lo;
    glm::dvec3 f;
    if (!cell(indexFromWorld(world), &lo, &f)) return SampleStatus::OutsideDomain;
    const glm::ivec3 hi = glm::min(lo + 1, grid_.dims - 1);
    if (!held_.contains(lo) || !held_.contains(hi)) return SampleStatus::OutsideRegion;
    if (steps_.size() == 1) {
        *v = trilinear(steps_[0], lo, f);
        return SampleStatus::Ok;
    }
    // Between stored steps: linear in time.
    // Time sums its steps: a rounding's worth past either end still counts as the end.
    const double last = static_cast<double>(steps_.size() - 1);
    const double slack = 1e-9 * std::max(1.0, last);
    double s = t / stepDuration_;
    if (!(s >= -slack && s <= last + slack)) return SampleStatus::OutsideDomain;
    s = std::clamp(s, 0.0, last);
    const int s0 = std::min(static_cast<int>(std::floor(s)), static_cast<int>(steps_.size()) - 2);
    const double w = s - s0;
    const glm::dvec3 a = trilinear(steps_[static_cast<std::size_t>(s0)], lo, f);
    const glm::dvec3 b = trilinear(steps_[static_cast<std::size_t>(s0) + 1], lo, f);
    *v = a + (b - a) * w;
    return SampleStatus::Ok;
}

bool FieldSampler::scalar(const std::vector<float>& values, const Box3i& box, glm::dvec3 world,
                          double* value) const {
    glm::ivec3 lo;
    glm::dvec3 f;
    if (!cell(indexFromWorld(world), &lo, &f)) return false;
    const glm::ivec3 step = glm::min(glm::ivec3(1), grid_.dims - 1);
    if (!box.contains(lo) || !box.contains(lo + step)) return false;
    const glm::ivec3 e = box.extent();
    *value = lerp3<double>(
        [&](glm::ivec3 p) {
            p -= box.lo;
            return static_cast<double>(
                values[(static_cast<std::size_t>(p.z) * e.y + p.y) * e.x + p.x]);
        },
        lo, step, f);
    return true;
}

}  // namespace kdswap
