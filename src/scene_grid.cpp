// The scene grid (see scene_grid.h).
#include "src/scene_grid.h"

#include <cmath>

#include "src/log.h"

namespace kdswap {

VolumeInfo sceneGrid(const std::vector<VolumeInfo>& volumes) {
    KDSWAP_CHECK(!volumes.empty());
    const VolumeInfo& first = volumes.front();
    if (volumes.size() == 1 && first.axisAligned()) return first;
    Box3d box = first.worldBox();
    for (const VolumeInfo& v : volumes) {
        const Box3d b = v.worldBox();
        box.lo = glm::min(box.lo, b.lo);
        box.hi = glm::max(box.hi, b.hi);
    }
    // World axis a runs along index axis j when column j of the direction is ±e_a.
    glm::dvec3 spacing(std::min(first.spacing.x, std::min(first.spacing.y, first.spacing.z)));
    glm::dvec3 along(0.0);
    int matched = 0;
    for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a)
            if (std::fabs(first.direction[j][a]) == 1.0 && along[a] == 0.0) {
                along[a] = first.spacing[j];
                ++matched;
            }
    if (matched == 3) spacing = along;
    VolumeInfo grid;
    grid.path = first.path;
    grid.format = "scene grid";
    grid.type = ScalarType::F32;
    grid.origin = box.lo;
    grid.spacing = spacing;
    for (int a = 0; a < 3; ++a) {
        // A whole number of voxels, up to rounding of the corners (1e-6 voxel).
        const double cells = std::ceil(box.extent()[a] / spacing[a] - 1e-6);
        if (!(cells < 2147483646.0))
            throw Error(fmt(first.path, ": the scene grid would have ", cells + 1,
                            " voxels along axis ", a, ": expected fewer than 2^31"));
        grid.dims[a] = static_cast<int>(std::max(cells, 0.0)) + 1;
    }
    return grid;
}

bool onGrid(const VolumeInfo& volume, const VolumeInfo& grid) {
    return volume.axisAligned() && grid.axisAligned() && volume.dims == grid.dims &&
           volume.origin == grid.origin && volume.spacing == grid.spacing;
}

bool overlaps(const Box3d& a, const Box3d& b) {
    return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
           a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

}  // namespace kdswap
