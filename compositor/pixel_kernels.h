// Per-format pixel kernels of the benchmark engine (compositor/strategies.h): premultiplied
// over on rows of packed pixels, depth min, and the half-float conversions. The row kernels
// are compiled for AVX2 (+F16C) and for baseline x86-64 and picked at run time, so the binary
// runs on any x86-64 and uses the wide units where the CPU has them.
#pragma once

#include <cstdint>

#include "compositor/frame.h"

namespace kdswap::comp {

// out = front over back for n pixels of `format`: C = Cf + (1 − αf)·Cb per channel.
//  - rgba32f, rgba16f: in float (rgba16f rounds the result to half, nearest even).
//  - rgba8: Cb·(255 − αf) rounded to the nearest integer as (t + (t >> 8)) >> 8 with
//    t = Cb·(255 − αf) + 128 (exact round(x/255) for x ≤ 255²), then Cf added, clamped to
//    255: within half a step of the float over of the same bytes.
// `out` may be exactly `front` or `back` (the in-place blend); no other overlap.
void overRow(PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
             std::uint8_t* out, int n);

// out = min(f, b) for n depths (out may be f or b).
void minDepthRow(const float* f, const float* b, float* out, int n);

float halfToFloat(std::uint16_t h);
std::uint16_t floatToHalf(float f);

}  // namespace kdswap::comp
