// The serial reference of sort-last compositing: premultiplied RGBA float images (with optional
// depth) in visibility order. The parallel compositor, which the renderer and the benchmark
// share, is compositor/strategies.h.
#pragma once

#include <vector>

#include "src/image.h"

namespace kdswap::comp {

// Composites images front to back with premultiplied over (depth: the nearest). All images
// have the same size; the result has depth when the inputs do.
Image compositeSerial(const std::vector<Image>& frontToBack);

}  // namespace kdswap::comp
