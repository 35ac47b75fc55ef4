// The serial references of sort-last compositing, what every parallel strategy must
// reproduce: premultiplied RGBA float images (with optional depth) in visibility order, and
// Frames in any pixel format with any blend operator. The parallel compositor, which the
// renderer and the benchmark share, is compositor/strategies.h; the references share none of
// its pixel kernels (compositor/pixel_kernels.h), so that a kernel bug cannot pass its tests.
#pragma once

#include <cstdint>
#include <vector>

#include "compositor/blend_op.h"
#include "compositor/frame.h"
#include "src/image.h"

namespace kdswap::comp {

// Composites images front to back with premultiplied over (depth: the nearest). All images
// have the same size; the result has depth when the inputs do.
Image compositeSerial(const std::vector<Image>& frontToBack);

// Composites frames front to back with `op` (compositor/blend_op.h), each taken as empty
// (transparent black, depth kNoDepth) outside its active rectangle; depth: the nearest. The
// result's active rectangle is the whole frame. All frames have the same size, format and
// depth layout (KDSWAP_CHECK). Every blend is blendPixelsSerial.
Frame compositeSerial(const std::vector<Frame>& frontToBack, BlendOp op = BlendOp::Over);

// The reference's own per-pixel blend, out = front `op` back for n pixels of `format`, in
// plain scalar code apart from the engine's kernels: each channel decoded to double, the op's
// formula, encoded back with the documented rounding:
//  - Over: C = Cf + (1 − αf)·Cb in double, rounded once to float (rgba32f) or to half,
//    nearest even (rgba16f); rgba8: Cf + round(Cb·(255 − αf)/255), clamped to 255 (the
//    integer rounding pixel_kernels.h documents, so rgba8 agrees with the kernel exactly).
//  - Max, Min: front empty (α = 0) → back, else back empty → front, else the channelwise
//    max (min): a selection, exact.
//  - Sum: the sum in double, rounded once to float or half (nearest even); rgba8: saturating.
// `out` may be exactly `front` or `back`.
void blendPixelsSerial(BlendOp op, PixelFormat format, const std::uint8_t* front,
                       const std::uint8_t* back, std::uint8_t* out, int n);

}  // namespace kdswap::comp
