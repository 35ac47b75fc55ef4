// Occlusion across bricks, GL-free. Early termination inside a brick cannot see that the bricks
// in front already made a pixel opaque; this pass tells each brick which screen tiles it can
// skip. Every render rank traces one ray per tile corner through its own brick
// (VolumeRenderer::cornerOpacity), takes a tile's opacity as the smallest of its four corners
// (quantized down to 1/255), and the ranks exchange these small maps. A rank skips a tile where
// the ranks in front of it in visibility order reach an opacity of at least `threshold`
// together: 1 − Π(1 − α_r) over them — the ray would have stopped at the front bricks anyway,
// as early termination stops it within one.
//
// The corner estimate is not a bound: a feature between a tile's corners can be thinner than
// the corners see. With the threshold above the early-termination opacity, what a skipped tile
// loses is at most 1 − threshold of the pixel, plus what the corners missed.
#pragma once

#include <cstdint>
#include <vector>

namespace kdswap::node {

struct TileGrid {
    int tileSize = 8;
    int tilesX = 0, tilesY = 0;  // ⌈width/tileSize⌉ × ⌈height/tileSize⌉
    int cornersX() const { return tilesX + 1; }
    int cornersY() const { return tilesY + 1; }
};

TileGrid tileGrid(int width, int height, int tileSize);

// Per tile, the smallest opacity of its four corners (cornersX × cornersY values, row by row;
// corner (i, j) at pixel (tileSize·i, tileSize·j), clamped to the corner grid), as floor(α·255).
std::vector<std::uint8_t> tileOpacity(const TileGrid& grid, const std::vector<float>& corners);

// The tiles (non-zero) the rank at visibility position `position` may skip, from every rank's
// tileOpacity (`byRank[r]` for render rank r) and the visibility order (order[i] = the rank at
// position i, front first).
std::vector<std::uint8_t> occludedTiles(const TileGrid& grid,
                                        const std::vector<std::vector<std::uint8_t>>& byRank,
                                        const std::vector<int>& order, int position,
                                        float threshold);

}  // namespace kdswap::node
