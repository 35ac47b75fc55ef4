// Resampling a brick to the grid its texture holds. The texture covers the brick's owned
// region plus kTextureMargin voxels on each side (clamped to the volume): half a voxel for
// trilinear sampling anywhere in the owned region, one more for the central differences of
// the gradient, and one more for the neighbouring sample that pre-integration and isosurface
// crossings read (a step of up to one voxel per axis beyond the owned region), so that normals,
// segments and crossings agree across seams. Upsampling uses Catmull–Rom; downsampling first
// low-passes with a discrete Gaussian (σ = factor/2) on the source grid, then interpolates
// with Catmull–Rom. Both steps reproduce linear fields exactly; beyond the volume's edge the
// data are extended antisymmetrically (v[−k] = 2·v[0] − v[k]), which keeps that property at
// the boundary too. The read region (`ghosted`) includes every voxel these filters touch, so
// the reconstruction is the same on both sides of every seam.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/box.h"
#include "src/kd_tree.h"
#include "src/volume.h"

namespace kdswap {

// Resolution of the brick grid: `native` keeps the voxels, otherwise each axis gets `res`
// samples (res ≥ 2).
struct BrickResolution {
    bool native = true;
    int res = 256;
};

// The ghost width (voxels on each side) that resampling a brick of `owned` voxels to
// `resolution` needs; the same formula on every rank.
int ghostWidth(const Box3i& owned, const BrickResolution& resolution);

// Voxels (index units) the texture domain reaches beyond the brick's owned region.
constexpr double kTextureMargin = 2.5;

// The texture-domain of a brick in continuous index space: ownedIndexRegion grown by
// kTextureMargin, clamped to [0, dims−1].
Box3d textureIndexDomain(const Brick& brick, glm::ivec3 volumeDims);

struct ResampledBrick {
    glm::ivec3 dims{0};         // samples per axis
    std::vector<float> values;  // x fastest; NaN voxels become transparent later
    // Continuous index-space positions of sample (0,0,0) and sample dims−1 (inclusive).
    Box3d indexDomain;
    Box3d ownedIndexRegion;  // what the brick draws (from Brick)
    float minValue = 0.0f;   // over finite samples
    float maxValue = 0.0f;
};

// Resamples `data` (which must cover brick.ghosted) to the brick's texture grid.
ResampledBrick resampleBrick(const VolumeRegion& data, const Brick& brick, glm::ivec3 volumeDims,
                             const BrickResolution& resolution);

// Where a brick's texels lie, as resampleBrick lays them out for a brick of a grid of
// `gridDims`: `dims` samples per axis over `indexDomain` (grid index space), sample j of axis
// a at lo + j·(hi − lo)/(dims − 1).
struct TextureLayout {
    glm::ivec3 dims{0};
    Box3d indexDomain;
    Box3d ownedIndexRegion;
};
TextureLayout textureLayout(const Brick& brick, glm::ivec3 gridDims,
                            const BrickResolution& resolution);

// Another volume onto the same texels: `layout` is a brick of the scene grid `grid`
// (src/scene_grid.h), and each texel's world point maps through `volume`'s own transform to
// its continuous index p. The value there is Catmull–Rom over the volume's voxels after the
// same Gaussian low-pass as resampleBrick's (σ = factor/2 along each index axis, the factor
// being the texel's extent along that axis in voxels), with the antisymmetric extension at
// the volume's faces; NaN (no data: transparent) where p lies outside the volume's box
// [0, dims − 1]. `label`: the value of the nearest voxel, never interpolated (label maps).
// `data` must cover sourceRegion(volume, layout, grid, label).
ResampledBrick resampleOnto(const VolumeRegion& data, const VolumeInfo& volume,
                            const TextureLayout& layout, const VolumeInfo& grid, bool label);

// The voxels of `volume` that resampleOnto reads for `layout`; empty when the texels and the
// volume do not overlap.
Box3i sourceRegion(const VolumeInfo& volume, const TextureLayout& layout, const VolumeInfo& grid,
                   bool label);

}  // namespace kdswap
