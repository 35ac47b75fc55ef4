// The blend kernels' throughput on this machine, measured in the run that uses it: the blend
// rate R of the benchmark's ideal-time model (host/bench_composite.cpp, docs/PERFORMANCE.md).
#pragma once

#include "compositor/blend_op.h"
#include "compositor/frame.h"

namespace kdswap::comp {

// Pixels per second of blendRow(op, format, …) in place on one core (plus the depth min with
// `withDepth`), best of 7 runs over one row of `pixels` random premultiplied pixels with
// alpha in [0, 1).
double measureBlendRate(PixelFormat format, bool withDepth, int pixels, BlendOp op = BlendOp::Over);

}  // namespace kdswap::comp
