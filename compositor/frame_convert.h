// Conversions between the renderer's float Image (src/image.h) and the compositing engine's
// Frame (compositor/frame.h) in any pixel format, and the clear of a Frame outside its active
// rectangle.
#pragma once

#include "compositor/frame.h"
#include "src/image.h"

namespace kdswap::comp {

// Transparent black (and kNoDepth) outside image.active, then active = the whole frame.
void clearOutsideActive(Frame& image);

// Conversions between the renderer's float Image and Frame (rgba16f: round to nearest
// even; rgba8: round(255·v) clamped to [0, 255]).
Frame toFrame(const Image& image, const Rect& active, PixelFormat format, bool withDepth);
Image toImage(const Frame& image);
// The renderer's brick: `active` of `image` into the rgba32f `frame` of the same size (depth
// too when the frame has it), frame.active = active; the rest of the frame is left as it was.
// Checked (KDSWAP_CHECK): rgba32f, sizes equal, depth only from an image that has it.
void copyInto(const Image& image, const Rect& active, Frame& frame);

}  // namespace kdswap::comp
