// Early termination across bricks, GL-free. A ray that stops inside one brick once its
// opacity reaches the early-termination threshold cannot see that the bricks in front already
// dimmed it: without help, each brick marches on to the full threshold of its own. Before a
// frame, every render rank traces one ray per tile corner through its own brick
// (VolumeRenderer::cornerOpacity) and the ranks exchange the small maps; a tile's opacity is
// the smallest of its four corners (quantized down to 1/255), and the transmittance in front
// of a rank is Π(1 − α_r) over the ranks before it in visibility order. Its rays then stop once
// that transmittance times their own is down to 1 − threshold (and tiles already that dark are
// skipped): the global early termination that one brick would apply.
//
// The corners are an estimate, not a bound: a feature between them can be thinner than they
// see. The smallest of four corners, rounded down, errs on the transparent side.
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
// corner (i, j) at pixel (tileSize·i, tileSize·j)), as floor(α·255).
std::vector<std::uint8_t> tileOpacity(const TileGrid& grid, const std::vector<float>& corners);

// Per tile, the transmittance in front of the rank at visibility position `position`:
// Π(1 − α/255) over the ranks before it (`byRank[r]` = tileOpacity of render rank r, order[i]
// = the rank at position i, front first). 1 for the front rank.
std::vector<float> frontTransmittance(const TileGrid& grid,
                                      const std::vector<std::vector<std::uint8_t>>& byRank,
                                      const std::vector<int>& order, int position);

}  // namespace kdswap::node
