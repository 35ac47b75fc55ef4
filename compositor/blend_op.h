// The blend operator of the compositing engine (compositor/strategies.h): premultiplied over
// for the renderer's composite of emission-absorption, and the commutative operators of its
// projections: maximum (MIP) and minimum (MinIP) intensity, and sum (average = Σ values /
// count). Every operator takes the nearest depth where frames carry one. The kernels are
// compositor/pixel_kernels.h; the engine's independent reference is compositeSerial
// (compositor/compositor.h).
#pragma once

#include <optional>
#include <string_view>

namespace kdswap::comp {

// Per pixel, front f and back b:
//  - Over: C = Cf + (1 − αf)·Cb per channel; associative, not commutative.
//  - Max, Min: coverage-aware. A pixel with α = 0 is empty: when f is empty the result is b,
//    else when b is empty it is f (all four channels, unchanged); otherwise the channelwise
//    max (min). The renderer's encoding: r = the max (min) data value along the ray, of any
//    sign, α = 1 where the ray had a sample, and empty pixels all zero (so all-zero, the
//    engine's clear, is the identity). Commutative and associative on such pixels; when two
//    empty pixels differ, which one survives depends on the bracketing.
//  - Sum: channelwise sum (the renderer's average: r = Σ values, g = samples, α = coverage
//    count); rgba8 saturates at 255. Commutative and associative up to float rounding.
enum class BlendOp { Over, Max, Min, Sum };

inline constexpr BlendOp kBlendOps[] = {BlendOp::Over, BlendOp::Max, BlendOp::Min, BlendOp::Sum};

const char* blendOpName(BlendOp op);  // "over", "max", "min", "sum"
// The operator named `name` (as blendOpName writes it), or nothing.
std::optional<BlendOp> parseBlendOp(std::string_view name);

}  // namespace kdswap::comp
