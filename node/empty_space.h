// Empty-space skipping for one brick, with no GL: the brick's texture in macro cells of kCell³
// texels, each with the (min, max) of every texel any sample inside it can touch (one texel
// of slack either way for the rounding of texture coordinates), and per frame the occupancy —
// which cells the classification can make visible. A cell that is not occupied contributes
// exactly nothing: every sample in it interpolates texels whose whole value range the
// transfer function maps to zero opacity (widened by one table bin for pre-integration, whose
// bilinear lookup reaches that far) and that holds no isovalue.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "src/box.h"
#include "src/resample.h"
#include "src/transfer_function.h"

namespace kdswap::node {

class EmptySpaceGrid {
  public:
    static constexpr int kCell = 8;

    EmptySpaceGrid() = default;
    explicit EmptySpaceGrid(const ResampledBrick& brick);

    glm::ivec3 cells() const { return cells_; }
    std::size_t cellCount() const { return ranges_.size(); }
    // (min, max) per cell, x fastest; (+inf, −inf) for a cell without a finite texel.
    const std::vector<glm::vec2>& ranges() const { return ranges_; }
    // Cell c covers the index-space box origin() + [c, c + 1)·size() (the last cells end at
    // the texture domain's far side).
    glm::dvec3 origin() const { return origin_; }
    glm::dvec3 size() const { return size_; }

    // 1 for cells where `tf` can produce opacity over [min − widen, max + widen] or whose
    // range holds one of `isoValues`; 0 elsewhere.
    std::vector<std::uint8_t> occupancy(const TransferFunction& tf, double widen,
                                        const float* isoValues, int isoCount) const;
    // 1 for cells with any finite texel (projections look at every value).
    std::vector<std::uint8_t> finiteCells() const;
    // The index box of the occupied cells, intersected with `owned`; lo > hi when none is.
    Box3d occupiedBox(const std::vector<std::uint8_t>& occupancy, const Box3d& owned) const;
    // Blocks of blockCells³ cells holding at least one occupied cell, as index boxes grown by
    // `grow` index units and clipped to `clip` (empty ones dropped): proxy geometry whose
    // faces bound where each ray has samples worth taking.
    std::vector<Box3d> occupiedBlocks(const std::vector<std::uint8_t>& occupancy, int blockCells,
                                      double grow, const Box3d& clip) const;

  private:
    glm::ivec3 cells_{0};
    glm::dvec3 origin_{0.0};
    glm::dvec3 size_{1.0};
    std::vector<glm::vec2> ranges_;
};

}  // namespace kdswap::node
