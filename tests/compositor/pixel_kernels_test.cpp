// Tests of the pixel kernels (compositor/pixel_kernels.h), serial: every blend operator in every
// format through the runtime dispatch (AVX2 / F16C where the CPU has them, with the generic
// code for the tails and rows shorter than a vector) against the serial reference's own scalar
// per-pixel blend (blendPixelsSerial, compositor/compositor.h), on rows of odd lengths, with
// `out` separate and aliasing `front` or `back`; and the half conversions.
//
// Agreement: max, min and sum, and over in rgba8 (the kernel's documented integer rounding,
// which the reference writes out as Cf + round(Cb·(255 − αf)/255)), bit for bit. Over in
// float: the kernel rounds three times in float (≤ 3u, u = 2^−24, for values in [0, 1]), the
// reference once from double (≤ u), so they differ by at most 4u (rgba32f); rgba16f adds both
// roundings to half (≤ 2^−12 each): 2^−11 + 3u.
#include "compositor/pixel_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "compositor/compositor.h"

namespace kdswap::comp {
namespace {

constexpr double kU = 1.0 / (1 << 24);

// A row of n pixels for `op` in `format`, NaN-free: over gets premultiplied pixels in [0, 1];
// max and min values in [−1, 1] (rgba8: any byte) with alpha 1 or random; sum values of any sign
// (rgba8: any byte, so that sums saturate), a tenth of them ties or ±0. About 15% of the
// pixels are empty (all zero), and for max/min another 5% have alpha 0 under non-zero colour
// (the rule's corner: front empty → back, else back empty → front).
std::vector<std::uint8_t> makeRow(std::mt19937& rng, BlendOp op, PixelFormat format, int n) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), centred(-1.0f, 1.0f);
    std::vector<std::uint8_t> row(n * bytesPerPixel(format), 0);
    for (int i = 0; i < n; ++i) {
        const float kind = unit(rng);
        if (kind < 0.15f) continue;  // empty
        float p[4];
        if (op == BlendOp::Over) {
            const float a = unit(rng) < 0.1f ? 1.0f : unit(rng);
            p[0] = a * unit(rng), p[1] = a * unit(rng), p[2] = a * unit(rng), p[3] = a;
        } else {
            // A tenth of the channels from a few values, so that ties and ±0 occur.
            const float few[] = {-0.0f, 0.0f, 0.5f, -0.5f};
            for (float& v : p)
                v = unit(rng) < 0.1f ? few[static_cast<int>(4 * unit(rng)) % 4] : centred(rng);
            if (op != BlendOp::Sum && unit(rng) < 0.5f) p[3] = 1.0f;
            if (op != BlendOp::Sum && kind < 0.2f) p[3] = 0.0f;
        }
        for (int c = 0; c < 4; ++c) {
            if (format == PixelFormat::Rgba32f) {
                std::memcpy(row.data() + 16 * i + 4 * c, &p[c], 4);
            } else if (format == PixelFormat::Rgba16f) {
                const std::uint16_t h = floatToHalf(p[c]);
                std::memcpy(row.data() + 8 * i + 2 * c, &h, 2);
            } else if (op == BlendOp::Over) {
                row[4 * i + c] = static_cast<std::uint8_t>(std::lround(255 * p[c]));
            } else {
                row[4 * i + c] = static_cast<std::uint8_t>(
                    c == 3 && p[3] == 0.0f
                        ? 0
                        : std::clamp(std::lround(255 * std::abs(p[c])), 1L, 255L));
            }
        }
    }
    return row;
}

double channelOf(PixelFormat format, const std::uint8_t* row, int i, int c) {
    if (format == PixelFormat::Rgba8) return row[4 * i + c] / 255.0;
    if (format == PixelFormat::Rgba16f) {
        std::uint16_t h;
        std::memcpy(&h, row + 8 * i + 2 * c, 2);
        return halfToFloat(h);
    }
    float v;
    std::memcpy(&v, row + 16 * i + 4 * c, 4);
    return v;
}

TEST(PixelKernels, EveryOpMatchesTheSerialPixelsOnOddRowsAndAliases) {
    std::mt19937 rng(11);
    const PixelFormat formats[] = {PixelFormat::Rgba8, PixelFormat::Rgba16f, PixelFormat::Rgba32f};
    for (BlendOp op : kBlendOps)
        for (PixelFormat format : formats)
            for (int n : {1, 7, 8, 9, 33, 1000})
                for (int alias = 0; alias < 3; ++alias) {  // out separate, = front, = back
                    const std::vector<std::uint8_t> f = makeRow(rng, op, format, n);
                    const std::vector<std::uint8_t> b = makeRow(rng, op, format, n);
                    std::vector<std::uint8_t> want(f.size());
                    blendPixelsSerial(op, format, f.data(), b.data(), want.data(), n);
                    std::vector<std::uint8_t> front = f, back = b, separate(f.size(), 0xab);
                    std::uint8_t* out = alias == 1   ? front.data()
                                        : alias == 2 ? back.data()
                                                     : separate.data();
                    blendRow(op, format, front.data(), back.data(), out, n);
                    const std::string what = std::string(blendOpName(op)) + " format " +
                                             std::to_string(static_cast<int>(format)) + " n " +
                                             std::to_string(n) + " alias " + std::to_string(alias);
                    if (alias != 1) {
                        EXPECT_EQ(front, f) << what;  // inputs untouched
                    }
                    if (alias != 2) {
                        EXPECT_EQ(back, b) << what;
                    }
                    if (op != BlendOp::Over || format == PixelFormat::Rgba8) {
                        EXPECT_EQ(std::memcmp(out, want.data(), want.size()), 0) << what;
                        continue;
                    }
                    const double bound =
                        format == PixelFormat::Rgba32f ? 4 * kU : 1.0 / 2048 + 3 * kU;
                    double worst = 0.0;
                    for (int i = 0; i < n; ++i)
                        for (int c = 0; c < 4; ++c)
                            worst = std::max(worst, std::abs(channelOf(format, out, i, c) -
                                                             channelOf(format, want.data(), i, c)));
                    EXPECT_LE(worst, bound) << what;
                }
}

// The coverage rule itself, on hand-made rgba32f pixels: an empty pixel (α = 0) leaves the
// other unchanged, negative values included; a plain channelwise max/min would not.
TEST(PixelKernels, MaxMinLeaveTheOtherPixelWhereOneIsEmpty) {
    const float empty[4] = {0, 0, 0, 0};
    const float data[4] = {-0.5f, 0.25f, -2.0f, 1.0f};
    for (BlendOp op : {BlendOp::Max, BlendOp::Min})
        for (bool emptyInFront : {true, false}) {
            float out[4];
            const float* f = emptyInFront ? empty : data;
            const float* b = emptyInFront ? data : empty;
            blendRow(op, PixelFormat::Rgba32f, reinterpret_cast<const std::uint8_t*>(f),
                     reinterpret_cast<const std::uint8_t*>(b), reinterpret_cast<std::uint8_t*>(out),
                     1);
            for (int c = 0; c < 4; ++c) EXPECT_EQ(out[c], data[c]) << blendOpName(op) << " " << c;
        }
}

// One blend of each format against the float over of the same stored values: rgba32f within
// 3u, rgba16f within a half rounding, rgba8 within half a step (so ±1/255).
TEST(PixelKernels, OverMatchesFloatReference) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> byte(0, 255);
    double worst8 = 0.0;
    for (int fa = 0; fa < 256; fa += 5)
        for (int ba = 0; ba < 256; ba += 3) {
            std::uint8_t f[4] = {0, 0, 0, static_cast<std::uint8_t>(fa)};
            std::uint8_t b[4] = {0, 0, 0, static_cast<std::uint8_t>(ba)};
            for (int k = 0; k < 3; ++k) {
                f[k] = static_cast<std::uint8_t>(byte(rng) * fa / 255);
                b[k] = static_cast<std::uint8_t>(byte(rng) * ba / 255);
            }
            std::uint8_t out[4];
            overRow(PixelFormat::Rgba8, f, b, out, 1);
            for (int k = 0; k < 4; ++k) {
                const double want = f[k] / 255.0 + (1.0 - fa / 255.0) * (b[k] / 255.0);
                worst8 = std::max(worst8, std::abs(out[k] / 255.0 - want));
            }
        }
    EXPECT_LE(worst8, 0.5 / 255 + 1e-12);

    // rgba16f through the dispatched kernel, rows long enough for the vector path and a tail.
    const int n = 37;
    std::vector<std::uint16_t> f(4 * n), b(4 * n), out(4 * n);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < n; ++i) {
        const float a = unit(rng), c = unit(rng);
        for (int k = 0; k < 3; ++k) f[4 * i + k] = floatToHalf(a * unit(rng));
        for (int k = 0; k < 3; ++k) b[4 * i + k] = floatToHalf(c * unit(rng));
        f[4 * i + 3] = floatToHalf(a), b[4 * i + 3] = floatToHalf(c);
    }
    overRow(PixelFormat::Rgba16f, reinterpret_cast<const std::uint8_t*>(f.data()),
            reinterpret_cast<const std::uint8_t*>(b.data()),
            reinterpret_cast<std::uint8_t*>(out.data()), n);
    double worst16 = 0.0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 4; ++k) {
            const double want = double(halfToFloat(f[4 * i + k])) +
                                (1.0 - halfToFloat(f[4 * i + 3])) * halfToFloat(b[4 * i + k]);
            worst16 = std::max(worst16, std::abs(halfToFloat(out[4 * i + k]) - want));
        }
    EXPECT_LE(worst16, 1.0 / 4096 + 3 * kU);
}

TEST(PixelKernels, HalfConversionRoundTripsAndRoundsToNearestEven) {
    for (int h = 0; h < 0x7c00; ++h)  // every finite non-negative half
        EXPECT_EQ(floatToHalf(halfToFloat(static_cast<std::uint16_t>(h))), h);
    EXPECT_EQ(floatToHalf(1.0f + 1.0f / 2048), floatToHalf(1.0f));  // tie → even
    EXPECT_EQ(floatToHalf(1.0f + 3.0f / 2048), 0x3c02);             // tie → even (up)
    EXPECT_EQ(floatToHalf(1e6f), 0x7c00);
}

// halfToFloat is the exact value of every code (the tests decode with it).
TEST(PixelKernels, HalfToFloatIsTheCodesValue) {
    for (int h = 0; h < 0x7c00; ++h) {
        const double m = h & 0x3ff, e = (h >> 10) & 0x1f;
        const double want = e == 0 ? std::ldexp(m, -24) : std::ldexp(1024 + m, int(e) - 25);
        EXPECT_EQ(double(halfToFloat(static_cast<std::uint16_t>(h))), want) << h;
        EXPECT_EQ(double(halfToFloat(static_cast<std::uint16_t>(h | 0x8000))), -want) << h;
    }
}

}  // namespace
}  // namespace kdswap::comp
