// A vector field's velocity at any point and time, from the voxels a rank holds: trilinear in
// space over a region of the grid (a brick and its ghosts), linear in time between the stored
// steps of a series. Every sample is computed from global voxel indices, so two ranks that hold
// the voxels a sample needs compute the same bits: lines traced across bricks equal the lines of
// one rank.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/volume.h"

namespace kdswap {

enum class SampleStatus {
    Ok,
    OutsideDomain,  // the point lies outside the grid's voxel centres, or the time outside the
                    // series
    OutsideRegion,  // inside the grid, but a voxel the sample needs is not held here
};

class FieldSampler {
  public:
    // `steps`: the held region of each stored step (components 3, one box for all); a steady
    // field has one. Step s is at time s·stepDuration.
    FieldSampler(const VolumeInfo& grid, std::vector<VolumeRegion> steps, double stepDuration);

    SampleStatus velocity(glm::dvec3 world, double t, glm::dvec3* v) const;
    // A scalar held over `scalarBox` (x fastest), trilinear at `world`; false when outside it.
    bool scalar(const std::vector<float>& values, const Box3i& scalarBox, glm::dvec3 world,
                double* value) const;

    glm::dvec3 indexFromWorld(glm::dvec3 world) const {
        return glm::dvec3(indexFromWorld_ * glm::dvec4(world, 1.0));
    }
    glm::dvec3 worldFromIndex(glm::dvec3 index) const {
        return glm::dvec3(worldFromIndex_ * glm::dvec4(index, 1.0));
    }
    const VolumeInfo& grid() const { return grid_; }
    const Box3i& held() const { return held_; }
    double duration() const { return stepDuration_ * static_cast<double>(steps_.size() - 1); }

  private:
    // The cell of `index` and the weights in it; false outside the grid.
    bool cell(glm::dvec3 index, glm::ivec3* lo, glm::dvec3* f) const;
    glm::dvec3 trilinear(const VolumeRegion& r, glm::ivec3 lo, glm::dvec3 f) const;

    VolumeInfo grid_;
    std::vector<VolumeRegion> steps_;
    double stepDuration_ = 1.0;
    Box3i held_;
    glm::dmat4 indexFromWorld_{1.0}, worldFromIndex_{1.0};
};

}  // namespace kdswap
