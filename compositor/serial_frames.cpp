// The serial Frame reference (contract in compositor/compositor.h): a chain of per-pixel
// blends written out in scalar double arithmetic, with its own half-float decode and encode,
// apart from the engine's kernels (compositor/pixel_kernels.cpp) on purpose: the engine's
// tests compare the two, so they must not share code.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "compositor/compositor.h"
#include "src/log.h"

namespace kdswap::comp {
namespace {

// Half code → value: ±m·2^−24 (subnormal), ±(1024 + m)·2^(e − 25), or inf / NaN.
double halfValue(std::uint16_t h) {
    const int e = (h >> 10) & 0x1f, m = h & 0x3ff;
    const double sign = (h & 0x8000) ? -1.0 : 1.0;
    if (e == 0) return sign * std::ldexp(m, -24);
    if (e == 31)
        return m ? std::numeric_limits<double>::quiet_NaN()
                 : sign * std::numeric_limits<double>::infinity();
    return sign * std::ldexp(1024 + m, e - 25);
}

// Value → half code, rounded to nearest even (std::nearbyint in the default rounding mode);
// past 65504 rounds to inf from 65520 on.
std::uint16_t halfCode(double v) {
    if (std::isnan(v)) return 0x7e00;
    const std::uint16_t sign = std::signbit(v) ? 0x8000 : 0;
    const double a = std::fabs(v);
    if (a < std::ldexp(1.0, -14)) {
        // Subnormal range: a multiple of 2^−24 (1024 of them is the smallest normal, 0x400).
        return static_cast<std::uint16_t>(sign | static_cast<int>(std::nearbyint(a * 16777216.0)));
    }
    int e = 0;
    std::frexp(a, &e);
    --e;                                               // a ∈ [2^e, 2^(e+1))
    double q = std::nearbyint(std::ldexp(a, 10 - e));  // 1024 … 2048
    if (q == 2048.0) q = 1024.0, ++e;
    if (e > 15) return static_cast<std::uint16_t>(sign | 0x7c00);
    return static_cast<std::uint16_t>(sign | (e + 15) << 10 | (static_cast<int>(q) - 1024));
}

// Channel c of pixel i of a row in `format`, as a double, and back.
double decode(PixelFormat format, const std::uint8_t* row, int i, int c) {
    switch (format) {
        case PixelFormat::Rgba8:
            return row[4 * i + c];
        case PixelFormat::Rgba16f: {
            std::uint16_t h;
            std::memcpy(&h, row + 8 * i + 2 * c, 2);
            return halfValue(h);
        }
        case PixelFormat::Rgba32f: {
            float v;
            std::memcpy(&v, row + 16 * i + 4 * c, 4);
            return v;
        }
    }
    return 0.0;
}

// Rgba8 takes an integer already rounded by the caller (saturated here).
void encode(PixelFormat format, double v, std::uint8_t* row, int i, int c) {
    switch (format) {
        case PixelFormat::Rgba8:
            row[4 * i + c] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
            return;
        case PixelFormat::Rgba16f: {
            const std::uint16_t h = halfCode(v);
            std::memcpy(row + 8 * i + 2 * c, &h, 2);
            return;
        }
        case PixelFormat::Rgba32f: {
            const float f = static_cast<float>(v);  // nearest
            std::memcpy(row + 16 * i + 4 * c, &f, 4);
            return;
        }
    }
}

}  // namespace

void blendPixelsSerial(BlendOp op, PixelFormat format, const std::uint8_t* front,
                       const std::uint8_t* back, std::uint8_t* out, int n) {
    for (int i = 0; i < n; ++i) {
        double f[4], b[4], r[4] = {0, 0, 0, 0};
        for (int c = 0; c < 4; ++c)
            f[c] = decode(format, front, i, c), b[c] = decode(format, back, i, c);
        switch (op) {
            case BlendOp::Over:
                for (int c = 0; c < 4; ++c) {
                    if (format == PixelFormat::Rgba8)
                        r[c] = f[c] + std::round(b[c] * (255.0 - f[3]) / 255.0);
                    else
                        r[c] = f[c] + (1.0 - f[3]) * b[c];  // C = Cf + (1 − αf)·Cb
                }
                break;
            case BlendOp::Max:
            case BlendOp::Min:
                // Coverage: an empty pixel (α = 0) leaves the other unchanged.
                for (int c = 0; c < 4; ++c) {
                    const double m = op == BlendOp::Max ? (f[c] > b[c] ? f[c] : b[c])
                                                        : (f[c] < b[c] ? f[c] : b[c]);
                    r[c] = f[3] == 0.0 ? b[c] : b[3] == 0.0 ? f[c] : m;
                }
                break;
            case BlendOp::Sum:
                for (int c = 0; c < 4; ++c) r[c] = f[c] + b[c];
                break;
        }
        for (int c = 0; c < 4; ++c) encode(format, r[c], out, i, c);
    }
}

Frame compositeSerial(const std::vector<Frame>& frontToBack, BlendOp op) {
    if (frontToBack.empty()) return {};
    const Frame& first = frontToBack.front();
    const std::size_t bpp = bytesPerPixel(first.format);
    const bool withDepth = !first.depth.empty();
    const std::size_t pixels = static_cast<std::size_t>(first.width) * first.height;
    // Start empty everywhere; then acc ← acc ∘ layer on each layer's active rectangle (outside
    // it the layer is empty, which leaves acc as it is for every op).
    Frame acc;
    acc.format = first.format, acc.width = first.width, acc.height = first.height;
    acc.active = {0, 0, acc.width, acc.height};
    acc.color.assign(pixels * bpp, 0);
    if (withDepth) acc.depth.assign(pixels, kNoDepth);
    for (std::size_t l = 0; l < frontToBack.size(); ++l) {
        const Frame& layer = frontToBack[l];
        KDSWAP_CHECK_EQ(layer.width, acc.width);
        KDSWAP_CHECK_EQ(layer.height, acc.height);
        KDSWAP_CHECK(layer.format == acc.format);
        KDSWAP_CHECK_EQ(layer.depth.empty(), !withDepth);
        KDSWAP_CHECK_EQ(layer.color.size(), pixels * bpp);
        const Rect a = layer.active.intersect(acc.active);
        for (int y = a.y0; y < a.y1 && !a.empty(); ++y) {
            const std::size_t at = static_cast<std::size_t>(y) * acc.width + a.x0;
            std::uint8_t* c = acc.color.data() + at * bpp;
            if (l == 0)
                std::memcpy(c, layer.color.data() + at * bpp, a.width() * bpp);  // empty ∘ x = x
            else
                blendPixelsSerial(op, acc.format, c, layer.color.data() + at * bpp, c, a.width());
            for (int x = 0; withDepth && x < a.width(); ++x)
                acc.depth[at + x] = std::min(acc.depth[at + x], layer.depth[at + x]);
        }
    }
    return acc;
}

}  // namespace kdswap::comp
