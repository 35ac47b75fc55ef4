// Images for the compositing benchmark (`kdswap bench composite`): one rank's premultiplied
// RGBA in a chosen pixel format, optionally with depth, meaningful inside `active`. The
// renderer's own path composites RGBA32F Image objects; the benchmark compares strategies and
// formats (and IceT) on these.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "src/image.h"

namespace kdswap::comp {

enum class PixelFormat { Rgba8, Rgba16f, Rgba32f };

inline std::size_t bytesPerPixel(PixelFormat f) {
    return f == PixelFormat::Rgba8 ? 4 : f == PixelFormat::Rgba16f ? 8 : 16;
}

struct BenchImage {
    PixelFormat format = PixelFormat::Rgba32f;
    int width = 0;
    int height = 0;
    Rect active;                      // pixels outside are transparent and never read
    std::vector<std::uint8_t> color;  // width·height·bytesPerPixel, row 0 at the top
    std::vector<float> depth;         // empty, or width·height (kNoDepth where empty)
};

}  // namespace kdswap::comp
