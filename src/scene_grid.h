// The scene grid: the one axis-aligned world grid that the k-d tree splits and that every
// brick's textures share, whatever the volumes' own grids. A scene of one axis-aligned volume
// renders on that volume's grid (its voxels are the texels). Otherwise the grid spans the
// union of the volumes' world boxes (the boxes of their voxel centres) with the voxel size of
// the first volume: per world axis, the spacing of the first volume's index axis that runs
// along it when its axes are the world's up to order and sign (flipped or permuted grids, the
// usual case), else its smallest spacing on every axis. The union's upper corner is rounded up
// to a whole voxel. Every volume is then resampled onto each brick through its own transform
// (src/resample.h), so fusion happens per sample.
#pragma once

#include <vector>

#include "src/volume.h"

namespace kdswap {

// Throws kdswap::Error when the grid would exceed 2^31 voxels along an axis.
VolumeInfo sceneGrid(const std::vector<VolumeInfo>& volumes);

// Whether `volume`'s voxels are exactly `grid`'s (same dims, origin, spacing, axis-aligned):
// its bricks resample with the separable path, voxel for voxel.
bool onGrid(const VolumeInfo& volume, const VolumeInfo& grid);

// Whether the world boxes of `a` and `b` overlap (closed boxes).
bool overlaps(const Box3d& a, const Box3d& b);

}  // namespace kdswap
