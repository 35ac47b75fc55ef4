// Blend-rate microbenchmark (compositor/blend_rate.h): the rows are built once, outside the
// timing, and blended in place as the engine's message rounds do (out = back).
#include "compositor/blend_rate.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <random>

#include "compositor/frame_convert.h"
#include "compositor/pixel_kernels.h"
#include "src/clock.h"

namespace kdswap::comp {

double measureBlendRate(PixelFormat format, bool withDepth, int pixels, BlendOp op) {
    Image a(pixels, 1, withDepth), b(pixels, 1, withDepth);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < pixels; ++i) {
        const float fa = unit(rng), ba = unit(rng);
        a.rgba()[i] = glm::vec4(fa * unit(rng), fa * unit(rng), fa * unit(rng), fa);
        b.rgba()[i] = glm::vec4(ba * unit(rng), ba * unit(rng), ba * unit(rng), ba);
    }
    const Frame fa = toFrame(a, a.bounds(), format, withDepth);
    Frame fb = toFrame(b, b.bounds(), format, withDepth);
    double best = std::numeric_limits<double>::infinity();
    for (int rep = 0; rep < 7; ++rep) {
        const auto t = Clock::now();
        blendRow(op, format, fa.color.data(), fb.color.data(), fb.color.data(), pixels);
        if (withDepth) minDepthRow(fa.depth.data(), fb.depth.data(), fb.depth.data(), pixels);
        best = std::min(best, secondsSince(t));
    }
    return pixels / std::max(best, 1e-9);
}

}  // namespace kdswap::comp
