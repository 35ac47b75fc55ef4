// Clearing parts of a Frame to transparent black (depth kNoDepth): the empty pixel of every
// blend operator (compositor/blend_op.h), which the engine writes where its active rectangle
// grows, the gather where no result covers, and clearOutsideActive outside the active
// rectangle. Internal to compositor/.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "compositor/frame.h"

namespace kdswap::comp {

// Transparent black (depth kNoDepth) on `r` (inside the frame).
inline void clearRect(Frame& image, const Rect& r) {
    const std::size_t bpp = bytesPerPixel(image.format);
    for (int y = r.y0; y < r.y1 && !r.empty(); ++y) {
        const std::size_t at = static_cast<std::size_t>(y) * image.width + r.x0;
        std::memset(image.color.data() + at * bpp, 0, r.width() * bpp);
        if (!image.depth.empty()) std::fill_n(image.depth.data() + at, r.width(), kNoDepth);
    }
}

// Clears outer − inner (inner ⊆ outer, or empty: all of outer) as four strips.
inline void clearAround(Frame& image, const Rect& outer, const Rect& inner) {
    if (inner.empty()) {
        clearRect(image, outer);
        return;
    }
    clearRect(image, {outer.x0, outer.y0, outer.x1, inner.y0});
    clearRect(image, {outer.x0, inner.y1, outer.x1, outer.y1});
    clearRect(image, {outer.x0, inner.y0, inner.x0, inner.y1});
    clearRect(image, {inner.x1, inner.y0, outer.x1, inner.y1});
}

}  // namespace kdswap::comp
