// Per-format pixel kernels of the compositing engine (compositor/strategies.h): the blend
// operators of compositor/blend_op.h (premultiplied over, coverage-aware max and min, sum) on
// rows of packed pixels, depth min, and the half-float conversions. The row kernels are
// compiled for AVX2 (+F16C) and for baseline x86-64 and picked at run time, so the binary runs
// on any x86-64 and uses the wide units where the CPU has them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "compositor/blend_op.h"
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

// out = front `op` back for n pixels of `format` (compositor/blend_op.h):
//  - Over: overRow.
//  - Max, Min: front empty (α = 0) → back, else back empty → front, else the channelwise
//    max (min) — a selection, so exact in every format (rgba16f keeps the input halves).
//  - Sum: the channelwise sum; rgba32f in float, rgba16f in float rounded to half (nearest
//    even; the float sum of two halves is exact or far from a half tie, so this is the
//    correctly rounded half sum), rgba8 saturating at 255 (exact).
// `out` may be exactly `front` or `back`; no other overlap. NaN inputs: unspecified.
void blendRow(BlendOp op, PixelFormat format, const std::uint8_t* front, const std::uint8_t* back,
              std::uint8_t* out, int n);

// out = min(f, b) for n depths (out may be f or b).
void minDepthRow(const float* f, const float* b, float* out, int n);

// Which kernels the runtime dispatch picked ("avx2+f16c", "avx2" or "generic").
const char* blendKernelName();

float halfToFloat(std::uint16_t h);
std::uint16_t floatToHalf(float f);

// n floats to halves (nearest even, as floatToHalf) and back (exact): the half-float pixel
// messages of CompositeOptions::halfMessages. F16C where the CPU has it.
void floatsToHalves(const float* in, std::uint16_t* out, std::size_t n);
void halvesToFloats(const std::uint16_t* in, float* out, std::size_t n);

}  // namespace kdswap::comp
