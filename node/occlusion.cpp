// Tile opacities and the transmittance in front of each brick (see occlusion.h).
#include "node/occlusion.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap::node {

TileGrid tileGrid(int width, int height, int tileSize) {
    KDSWAP_CHECK(width > 0 && height > 0 && tileSize > 0);
    return {tileSize, (width + tileSize - 1) / tileSize, (height + tileSize - 1) / tileSize};
}

std::vector<std::uint8_t> tileOpacity(const TileGrid& g, const std::vector<float>& corners) {
    KDSWAP_CHECK_EQ(corners.size(), static_cast<std::size_t>(g.cornersX()) * g.cornersY());
    std::vector<std::uint8_t> out(static_cast<std::size_t>(g.tilesX) * g.tilesY);
    const auto at = [&](int i, int j) {
        return corners[static_cast<std::size_t>(j) * g.cornersX() + i];
    };
    for (int j = 0; j < g.tilesY; ++j)
        for (int i = 0; i < g.tilesX; ++i) {
            const float a = std::min({at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
            // Rounded down: the quantized value never claims more than the corners saw.
            out[static_cast<std::size_t>(j) * g.tilesX + i] =
                static_cast<std::uint8_t>(std::clamp(std::floor(a * 255.0f), 0.0f, 255.0f));
        }
    return out;
}

std::vector<float> frontTransmittance(const TileGrid& g,
                                      const std::vector<std::vector<std::uint8_t>>& byRank,
                                      const std::vector<int>& order, int position) {
    const std::size_t n = static_cast<std::size_t>(g.tilesX) * g.tilesY;
    KDSWAP_CHECK(position >= 0 && position < static_cast<int>(order.size()));
    std::vector<float> t(n, 1.0f);
    for (int p = 0; p < position; ++p) {
        const std::vector<std::uint8_t>& a = byRank[order[p]];
        KDSWAP_CHECK_EQ(a.size(), n);
        for (std::size_t i = 0; i < n; ++i) t[i] *= 1.0f - a[i] / 255.0f;
    }
    return t;
}

}  // namespace kdswap::node
