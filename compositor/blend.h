// The float blend of the serial reference (compositeSerial over Image): premultiplied over and
// nearest depth on pixel rectangles addressed in frame coordinates. Deliberately apart from the
// parallel engine's kernels (compositor/pixel_kernels.h: SIMD, rgba8/16f/32f), so that the
// reference the engine is tested against does not share its code.
#pragma once

#include <cstddef>
#include <glm/glm.hpp>

#include "src/image.h"

namespace kdswap::comp {

// Pixels of a buffer in frame coordinates: frame pixel (x, y) lies at
// rgba[(y − y0)·stride + (x − x0)] (and depth likewise; depth may be null).
struct PixelView {
    glm::vec4* rgba = nullptr;
    float* depth = nullptr;
    int x0 = 0, y0 = 0;
    std::ptrdiff_t stride = 0;
};

struct ConstPixelView {
    const glm::vec4* rgba = nullptr;
    const float* depth = nullptr;
    int x0 = 0, y0 = 0;
    std::ptrdiff_t stride = 0;

    ConstPixelView() = default;
    ConstPixelView(const glm::vec4* rgba_, const float* depth_, int x0_, int y0_,
                   std::ptrdiff_t stride_)
        : rgba(rgba_), depth(depth_), x0(x0_), y0(y0_), stride(stride_) {}
    ConstPixelView(const PixelView& v)  // NOLINT: a mutable view reads as a const one
        : rgba(v.rgba), depth(v.depth), x0(v.x0), y0(v.y0), stride(v.stride) {}
};

// The whole frame of `image` (depth included when it has one).
PixelView viewOf(Image& image);
ConstPixelView viewOf(const Image& image);

// into = front over back on `rect`: C = Cf + (1 − αf)·Cb per channel, depth = min(zf, zb)
// when all three views carry depth. `into` may be the very same pixels as `front` or `back`
// (an in-place blend); any other overlap is not allowed.
void blendRect(ConstPixelView front, ConstPixelView back, const Rect& rect, PixelView into);

// Clears the part of `outer` that lies outside `inner` (at most four bands) to transparent
// black and depth kNoDepth.
void clearOutside(PixelView into, const Rect& outer, const Rect& inner);

}  // namespace kdswap::comp
