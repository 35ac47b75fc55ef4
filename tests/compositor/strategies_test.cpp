// Tests of the compositing engine (compositor/strategies.h): every blend operator, strategy and
// message option, every pixel format, with and without depth, on sparse and dense layers in
// random visibility orders, by messages and in shared windows (whole machine, pretend nodes),
// against the exact (double) composite of the same quantised layers computed here, and the
// serial reference (compositeSerial) against the same. Every rank takes part in every
// composite whatever its checks found.
//
// Tolerances, derived, per operator:
//  - Over, as in compositor_test.cpp: if one over rounds each output channel by at most r,
//    the colour-plus-alpha error M = e_C + e_α of any bracketing of N layers grows by at most
//    2r per blend (M_out ≤ M_f + M_b + 2r since Cb ≤ αb), so every channel is within
//    2r·(N − 1) of the exact composite.
//     - rgba32f: r = 3u (u = 2^−24: 1 − αf, the product, the sum).
//     - rgba16f: the float over (3u) then rounding to half, ≤ 2^−12 for values in [0, 1]:
//       r = 2^−12 + 3u.
//     - rgba8: the integer over rounds once to the nearest step, r = 0.5/255, so the bound is
//       (N − 1)/255; for two layers that is the issue's ±1/255.
//  - Max, Min: every blend selects one of its inputs, so any bracketing is exact in every
//    format: equality with the exact composite.
//  - Sum: rgba8 saturates, and a saturating sum of non-negative integers is exact in any
//    order: equality. Float: each of the N − 1 additions of any bracketing is correctly
//    rounded, |fl(a + b) − (a + b)| ≤ ρ·|a + b| + η with ρ = 2^−24, η = 0 (rgba32f; a
//    subnormal sum is exact) or ρ = 2^−11, η = 2^−25 (rgba16f, half ulp of a normal and of a
//    subnormal half; the kernel's float sum rounded to half is the correctly rounded half
//    sum, pixel_kernels.h), and every partial sum is at most S = Σ|x_i| (plus errors), so
//    |ŝ − s| ≤ (N − 1)·(ρ·S + η) / (1 − (N − 1)·ρ), per pixel and channel.
// Depth is a min: exact.
//  - Half messages (CompositeOptions::halfMessages, rgba32f frames only): a message rounds each
//    channel of the pixels it carries once to the nearest half: by at most 2^−12 for values in
//    [0, 1] (half an ulp of [0.5, 1)), relative 2^−11 above (and 2^−25 for subnormals). Every
//    blend takes at most one input that has just travelled (the other is the receiver's own),
//    and a value rounded to half stays exact under a second rounding, so:
//     - Over: each blend adds that rounding of one input to M: r = 2^−12 + 3u, the rgba16f
//       bound;
//     - Max, Min: the selected value carries at most one rounding: 2^−11·S + 2^−25, S = Σ|x|;
//     - Sum: each addition also rounds one input: ρ = 2^−11 + 2^−24, η = 2^−25.
//    A gather with half messages rounds the result once more: + 2^−12 (Over), + 2^−11·S +
//    2^−25 (Sum); Max and Min keep one rounding.
#include "compositor/strategies.h"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include "compositor/compositor.h"
#include "compositor/frame_convert.h"
#include "compositor/gather.h"
#include "compositor/pixel_kernels.h"
#include "tests/compositor/machines.h"

namespace kdswap::comp {
namespace {

constexpr double kU = 1.0 / (1 << 24);

double roundingOf(PixelFormat f) {
    switch (f) {
        case PixelFormat::Rgba32f:
            return 3 * kU;
        case PixelFormat::Rgba16f:
            return 1.0 / 4096 + 3 * kU;
        case PixelFormat::Rgba8:
            return 0.5 / 255;
    }
    return 1.0;
}

struct Layout {
    int width = 0, height = 0;
    PixelFormat format = PixelFormat::Rgba32f;
    bool withDepth = false;
    bool dense = false;
    unsigned seed = 0;
    BlendOp op = BlendOp::Over;
};

// One non-empty pixel of the renderer's encoding for `op` (rgba8 takes [0, 1] as toFrame
// clamps; the float formats any sign where the op allows):
//  - Over: premultiplied, colour ≤ alpha, some alphas exactly 1;
//  - Max, Min: r, g, b in [−1, 1] (rgba8: [0, 1]), alpha 1 or in [0.02, 1] (never 0);
//  - Sum: r, b values, g a sample count 1 … 3, alpha the coverage count 1 (rgba8: counts in
//    steps of 1/255, and values up to 1 so that sums saturate).
glm::vec4 makePixel(std::mt19937& rng, const Layout& c) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), centred(-1.0f, 1.0f);
    const bool bytes = c.format == PixelFormat::Rgba8;
    auto value = [&]() { return bytes ? unit(rng) : centred(rng); };
    switch (c.op) {
        case BlendOp::Over: {
            const float pick = unit(rng);
            const float a = pick < 0.1f ? 1.0f : unit(rng);
            return glm::vec4(a * unit(rng), a * unit(rng), a * unit(rng), a);
        }
        case BlendOp::Max:
        case BlendOp::Min: {
            const float a = unit(rng) < 0.5f ? 1.0f : 0.02f + 0.98f * unit(rng);
            return glm::vec4(value(), value(), value(), a);
        }
        case BlendOp::Sum: {
            const float count = float(1 + static_cast<int>(3 * unit(rng)) % 3);
            return glm::vec4(value(), bytes ? count / 255 : count, value(),
                             bytes ? 1.0f / 255 : 1.0f);
        }
    }
    return glm::vec4(0.0f);
}

// Rank `rank`'s layer: pixels of makePixel with empty (all-zero) runs inside the active
// rectangle, poison outside it (NaN / 255 bytes, depth −1) so that any read shows.
Frame makeLayer(const Layout& c, int rank) {
    std::mt19937 rng(c.seed * 7919u + static_cast<unsigned>(rank) * 104729u + 3u);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Image f(c.width, c.height, c.withDepth);
    Rect active{0, 0, c.width, c.height};
    if (!c.dense) {
        std::uniform_int_distribution<int> kind(0, 7), xs(0, c.width), ys(0, c.height);
        const int k = kind(rng);
        if (k == 0) {
            active = {};
        } else if (k > 2) {
            int x0 = xs(rng), x1 = xs(rng), y0 = ys(rng), y1 = ys(rng);
            active = {std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)};
        }
    }
    bool run = false;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            if (unit(rng) < 0.1f) run = !run;  // empty runs, for the encoder and the coverage
            const bool empty = run || unit(rng) < 0.05f;
            f.at(x, y) = empty ? glm::vec4(0.0f) : makePixel(rng, c);
            if (c.withDepth)
                f.depthAt(x, y) = run || unit(rng) < 0.2f ? kNoDepth : 10.0f * unit(rng);
        }
    Frame b = toFrame(f, active, c.format, c.withDepth);
    const std::size_t bpp = bytesPerPixel(c.format);
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            if (x >= active.x0 && x < active.x1 && y >= active.y0 && y < active.y1) continue;
            const std::size_t i = static_cast<std::size_t>(y) * c.width + x;
            std::uint8_t* p = b.color.data() + i * bpp;
            if (c.format == PixelFormat::Rgba8) {
                std::memset(p, 255, bpp);
            } else if (c.format == PixelFormat::Rgba16f) {
                const std::uint16_t nan = 0x7e00;
                for (int k = 0; k < 4; ++k) std::memcpy(p + 2 * k, &nan, 2);
            } else {
                const float nan = std::numeric_limits<float>::quiet_NaN();
                for (int k = 0; k < 4; ++k) std::memcpy(p + 4 * k, &nan, 4);
            }
            if (c.withDepth) b.depth[i] = -1.0f;
        }
    return b;
}

std::vector<int> makeOrder(unsigned seed, int size) {
    std::vector<int> order(size);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(seed * 31u + 17u);
    std::shuffle(order.begin(), order.end(), rng);
    return order;
}

// Channel k of pixel i as a double: rgba8 in steps (0 … 255), so that its sums are exact.
double channel(const Frame& f, std::size_t i, int k) {
    switch (f.format) {
        case PixelFormat::Rgba8:
            return f.color[4 * i + k];
        case PixelFormat::Rgba16f: {
            std::uint16_t h;
            std::memcpy(&h, f.color.data() + 8 * i + 2 * k, 2);
            return halfToFloat(h);
        }
        case PixelFormat::Rgba32f: {
            float v;
            std::memcpy(&v, f.color.data() + 16 * i + 4 * k, 4);
            return v;
        }
    }
    return 0.0;
}

// The exact composite of `layers` (front first, each empty outside its active rectangle) at
// pixel i, in double and in the units of channel(); *absSum = Σ|x| per channel (the bounds of
// Sum, and of Max and Min with half messages).
// `plain`: max/min without the coverage rule (every layer's pixel takes part, empty or not):
// what a kernel that ignored coverage would compute.
void exactPixel(const std::vector<Frame>& layers, BlendOp op, std::size_t i, double acc[4],
                double absSum[4], bool plain = false) {
    const bool bytes = layers[0].format == PixelFormat::Rgba8;
    for (int k = 0; k < 4; ++k) acc[k] = 0.0, absSum[k] = 0.0;
    bool first = true;
    for (const Frame& l : layers) {
        const int x = static_cast<int>(i % l.width), y = static_cast<int>(i / l.width);
        const bool inside =
            x >= l.active.x0 && x < l.active.x1 && y >= l.active.y0 && y < l.active.y1;
        double p[4] = {0, 0, 0, 0};
        if (inside)
            for (int k = 0; k < 4; ++k) p[k] = channel(l, i, k);
        if (op != BlendOp::Sum)  // Sum's own loop adds them
            for (int k = 0; k < 4; ++k) absSum[k] += std::abs(p[k]);
        const bool empty = p[3] == 0.0;
        switch (op) {
            case BlendOp::Over: {
                // C = Cf + (1 − αf)·Cb, front to back: acc ← acc over p.
                const double t = 1.0 - (bytes ? acc[3] / 255 : acc[3]);
                for (int k = 0; k < 4; ++k) acc[k] += t * p[k];
                break;
            }
            case BlendOp::Max:
            case BlendOp::Min:
                if (!plain && empty) break;
                for (int k = 0; k < 4; ++k)
                    acc[k] = first                ? p[k]
                             : op == BlendOp::Max ? std::max(acc[k], p[k])
                                                  : std::min(acc[k], p[k]);
                first = false;
                break;
            case BlendOp::Sum:
                for (int k = 0; k < 4; ++k) acc[k] += p[k], absSum[k] += std::abs(p[k]);
                break;
        }
    }
    if (op == BlendOp::Sum && bytes)
        for (int k = 0; k < 4; ++k) acc[k] = std::min(acc[k], 255.0);
}

// The bound on |result − exact| at a channel (see the top of the file), in channel() units.
double boundOf(BlendOp op, PixelFormat format, int layers, double absSum, bool half,
               bool halfGather) {
    const int additions = std::max(0, layers - 1);
    if (half && format == PixelFormat::Rgba32f) {
        const double gathered = halfGather ? 1.0 : 0.0;
        switch (op) {
            case BlendOp::Over:
                return 2.0 * (1.0 / 4096 + 3 * kU) * std::max(1, additions) + gathered / 4096;
            case BlendOp::Max:
            case BlendOp::Min:
                return absSum / 2048 + 1.0 / (1 << 25);
            case BlendOp::Sum: {
                const double rho = 1.0 / 2048 + kU, eta = 1.0 / (1 << 25);
                return additions * (rho * absSum + eta) / (1.0 - additions * rho) +
                       gathered * (absSum / 2048 + eta);
            }
        }
    }
    switch (op) {
        case BlendOp::Over:
            return 2.0 * roundingOf(format) * std::max(1, additions) *
                   (format == PixelFormat::Rgba8 ? 255 : 1);
        case BlendOp::Max:
        case BlendOp::Min:
            return 0.0;
        case BlendOp::Sum: {
            if (format == PixelFormat::Rgba8) return 0.0;
            const double rho = format == PixelFormat::Rgba32f ? kU : 1.0 / 2048;
            const double eta = format == PixelFormat::Rgba32f ? 0.0 : 1.0 / (1 << 25);
            return additions * (rho * absSum + eta) / (1.0 - additions * rho);
        }
    }
    return 0.0;
}

struct Verdict {
    long long outside = 0;   // channels beyond their bound (NaN included)
    long long depthBad = 0;  // depths other than the exact min
    double worstRatio = 0;   // largest error / bound where the bound is not 0
    std::string first;       // where the first channel beyond its bound is, and by how much
};

// `result` (a whole frame: every pixel meaningful) against the exact composite of `layers`.
Verdict checkAgainstExact(const Frame& result, const std::vector<Frame>& layers, BlendOp op,
                          bool half = false, bool halfGather = false) {
    Verdict v;
    const std::size_t n = static_cast<std::size_t>(result.width) * result.height;
    const int N = static_cast<int>(layers.size());
    for (std::size_t i = 0; i < n; ++i) {
        double acc[4], absSum[4];
        exactPixel(layers, op, i, acc, absSum);
        for (int k = 0; k < 4; ++k) {
            const double got = channel(result, i, k);
            const double error = std::abs(got - acc[k]);
            const double bound = boundOf(op, result.format, N, absSum[k], half, halfGather);
            if (!(error <= bound)) {
                if (v.outside++ == 0)
                    v.first = "pixel " + std::to_string(i) + " channel " + std::to_string(k) +
                              ": got " + std::to_string(got) + ", exact " + std::to_string(acc[k]) +
                              ", bound " + std::to_string(bound);
            } else if (bound > 0) {
                v.worstRatio = std::max(v.worstRatio, error / bound);
            }
        }
        if (!result.depth.empty()) {
            float z = kNoDepth;
            for (const Frame& l : layers) {
                const int x = static_cast<int>(i % l.width), y = static_cast<int>(i / l.width);
                if (x >= l.active.x0 && x < l.active.x1 && y >= l.active.y0 && y < l.active.y1)
                    z = std::min(z, l.depth[i]);
            }
            v.depthBad += result.depth[i] != z;
        }
    }
    return v;
}

struct Config {
    CompositeOptions options;
    std::string name;
};

std::vector<Config> allConfigs() {
    std::vector<Config> configs;
    std::vector<std::pair<Strategy, int>> strategies = {
        {Strategy::BinarySwap, 2}, {Strategy::BinarySwap23, 2}, {Strategy::RadixK, 2},
        {Strategy::RadixK, 3},     {Strategy::RadixK, 4},       {Strategy::RadixK, 8},
        {Strategy::DirectSend, 2}};
    for (const auto& [s, k] : strategies)
        for (int bits = 0; bits < 8; ++bits) {
            Config c;
            c.options.strategy = s;
            c.options.radixK = k;
            c.options.activeRects = (bits & 1) == 0;
            c.options.rle = (bits & 2) != 0;
            c.options.lz4 = (bits & 4) != 0;
            // Raw messages in bands of rows (the images here are small: bands of 1 KiB).
            if (bits % 2 == 0) c.options.bandBytes = 1024;
            c.name = std::string(strategyName(s)) + " k=" + std::to_string(k) +
                     " active=" + std::to_string(c.options.activeRects) +
                     " rle=" + std::to_string(c.options.rle) +
                     " lz4=" + std::to_string(c.options.lz4) +
                     " band-bytes=" + std::to_string(c.options.bandBytes);
            configs.push_back(c);
            // Half messages for the strategies of the renderer and the extremes of the others,
            // raw (banded and whole), rle and lz4.
            const bool halfToo = s == Strategy::BinarySwap || s == Strategy::DirectSend ||
                                 (s == Strategy::RadixK && k == 3);
            if (halfToo && (bits == 0 || bits == 1 || bits == 2 || bits == 4)) {
                c.options.halfMessages = true;
                c.name += " half";
                configs.push_back(c);
            }
        }
    return configs;
}

std::string describe(const Layout& c, int ranks) {
    return std::string(blendOpName(c.op)) + " " + std::to_string(c.width) + "x" +
           std::to_string(c.height) + " format=" + std::to_string(static_cast<int>(c.format)) +
           " depth=" + std::to_string(c.withDepth) + " dense=" + std::to_string(c.dense) +
           " ranks=" + std::to_string(ranks);
}

constexpr PixelFormat kFormats[] = {PixelFormat::Rgba8, PixelFormat::Rgba16f, PixelFormat::Rgba32f};

// Every op × strategy × message option × format, depth on and off for each op, strategy and
// format (the depth bit turns with the option bits and differs between formats and ops).
TEST(Strategies, EveryStrategyAndOptionMatchesTheReference) {
    const Communicator comm(MPI_COMM_WORLD);
    const int sizes[][2] = {{37, 23}, {64, 48}, {1, 1}, {101, 7}, {16, 33}};
    unsigned seed = 1;
    int index = 0, configIndex = 0;
    double worstRatio = 0.0;
    for (const Config& config : allConfigs()) {
        ++configIndex;
        for (int f = 0; f < 3; ++f)
            for (int o = 0; o < 4; ++o) {
                ++index;
                Layout c;
                c.width = sizes[index % 5][0];
                c.height = sizes[index % 5][1];
                c.format = kFormats[f];
                c.op = kBlendOps[o];
                c.withDepth = (configIndex + f + o) % 2 == 1;
                c.dense = index % 7 == 0;
                c.seed = seed++;
                Frame image = makeLayer(c, comm.rank());
                const std::vector<int> order = makeOrder(c.seed, comm.size());
                CompositeOptions options = config.options;
                options.op = c.op;
                CompositeStats st;
                const Rect region = composite(comm, image, order, {}, options, &st).region;
                std::vector<Rect> regions(comm.size());
                comm.allGather(&region, sizeof region, regions.data());
                const Frame gathered = gatherBench(comm, 0, region, image);
                long long sums[2] = {0, 0}, mine[2] = {st.bytesSent, st.bytesReceived};
                MPI_Allreduce(mine, sums, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
                const std::string what = config.name + " " + describe(c, comm.size());
                EXPECT_EQ(sums[0], sums[1]) << what;
                long long area = 0;
                for (const Rect& r : regions) area += r.area();
                EXPECT_EQ(area, static_cast<long long>(c.width) * c.height) << what;
                if (comm.rank() != 0) continue;
                std::vector<Frame> layers;
                for (int r : order) layers.push_back(makeLayer(c, r));
                const Verdict v = checkAgainstExact(gathered, layers, c.op, options.halfMessages);
                EXPECT_EQ(v.outside, 0) << what << ": " << v.first;
                EXPECT_EQ(v.depthBad, 0) << what;
                const Verdict serial =
                    checkAgainstExact(compositeSerial(layers, c.op), layers, c.op);
                EXPECT_EQ(serial.outside, 0) << "serial " << what << ": " << serial.first;
                EXPECT_EQ(serial.depthBad, 0) << "serial " << what;
                worstRatio = std::max(worstRatio, v.worstRatio);
            }
    }
    if (comm.rank() == 0)
        std::printf("strategies at %d ranks: worst error / bound %.3g\n", comm.size(), worstRatio);
}

// The same against the exact composite with the frames in a shared window: rounds among ranks
// of one (pretend) node read in place, the others send messages, and with delivery the last
// round writes into rank 0's frame; gathered in place onto rank 0. Node sizes 1 (all messages),
// 2 and 3 (mixed rounds, nodes of unequal luck in the order) and the whole machine; every op.
TEST(Strategies, InPlaceRoundsMatchTheReference) {
    const Communicator comm(MPI_COMM_WORLD);
    const Machines machines(comm);
    unsigned seed = 500;
    int index = 0;
    for (const Config& config : allConfigs()) {
        if (config.options.rle || config.options.lz4) continue;  // message encodings
        for (PixelFormat format : kFormats)
            for (int nodeSize : {0, 1, 2, 3})
                for (int o = 0; o < 4; ++o) {
                    ++index;
                    Layout c;
                    c.width = 29 + index % 11;
                    c.height = 17 + index % 13;
                    c.format = format;
                    c.op = kBlendOps[o];
                    c.withDepth = (index / 4 + o) % 2 == 1;
                    c.dense = index % 5 == 0;
                    c.seed = seed++;
                    Frame image = makeLayer(c, comm.rank());
                    const std::vector<int> order = makeOrder(c.seed, comm.size());
                    CompositeStats st;
                    CompositeResult result;
                    {
                        SharedFrames shared(comm, image, nodeSize);
                        CompositeOptions options = config.options;
                        options.op = c.op;
                        options.shared = &shared;
                        options.deliverTo = index % 3 == 0 ? -1 : 0;
                        result = composite(comm, image, order, {}, options, &st);
                        gatherInPlace(comm, 0, result, image, &shared, options.halfMessages);
                        comm.barrier();  // nobody reads a frame any more
                        // Every rank reads its partners in place when the machine is a node
                        // (and the job runs on one machine).
                        if (nodeSize == 0 && machines.one()) {
                            EXPECT_EQ(st.roundsInPlace, st.rounds);
                        }
                        if (nodeSize == 1) {
                            EXPECT_EQ(st.roundsInPlace, 0);
                        }
                        // ... and then delivers every piece but the root's into its frame.
                        if (nodeSize == 0 && options.deliverTo == 0 && comm.rank() != 0 &&
                            machines.one() && !result.region.empty()) {
                            EXPECT_TRUE(result.delivered);
                        }
                        // Across machines, only from rank 0's.
                        if (result.delivered) {
                            EXPECT_TRUE(machines.same(comm.rank(), 0));
                        }
                    }
                    long long sums[2] = {0, 0}, mine[2] = {st.bytesSent, st.bytesReceived};
                    MPI_Allreduce(mine, sums, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
                    const std::string what = config.name +
                                             " node-size=" + std::to_string(nodeSize) + " " +
                                             describe(c, comm.size());
                    EXPECT_EQ(sums[0], sums[1]) << what;
                    if (comm.rank() != 0) continue;
                    std::vector<Frame> layers;
                    for (int r : order) layers.push_back(makeLayer(c, r));
                    const bool half = config.options.halfMessages;
                    const Verdict v = checkAgainstExact(image, layers, c.op, half, half);
                    EXPECT_EQ(v.outside, 0) << what << ": " << v.first;
                    EXPECT_EQ(v.depthBad, 0) << what;
                    EXPECT_FALSE(image.color.lent()) << what;  // given back with the window
                }
    }
}

// The max/min layers exercise the coverage rule: on them, max and min without it (empty pixels
// taking part as the zeros they hold) differ from the exact composite, so a kernel or an
// engine path that ignored coverage fails the tests above. (rgba8 max is the exception: its
// values are ≥ 0, so max with an all-zero pixel leaves the other either way.) Serial, every rank.
TEST(Strategies, MaxMinLayersExerciseCoverage) {
    for (BlendOp op : {BlendOp::Max, BlendOp::Min})
        for (PixelFormat format : kFormats) {
            if (op == BlendOp::Max && format == PixelFormat::Rgba8) continue;
            Layout c;
            c.width = 37, c.height = 23, c.format = format, c.op = op, c.seed = 9;
            c.dense = true;
            std::vector<Frame> layers;
            for (int r = 0; r < 3; ++r) layers.push_back(makeLayer(c, r));
            long long differ = 0, negative = 0, emptyInside = 0;
            for (std::size_t i = 0; i < static_cast<std::size_t>(c.width) * c.height; ++i) {
                double exact[4], plain[4], unused[4];
                exactPixel(layers, op, i, exact, unused);
                exactPixel(layers, op, i, plain, unused, true);
                for (int k = 0; k < 4; ++k) differ += exact[k] != plain[k];
                const Frame& l = layers[0];
                const int x = static_cast<int>(i % c.width), y = static_cast<int>(i / c.width);
                if (x >= l.active.x0 && x < l.active.x1 && y >= l.active.y0 && y < l.active.y1) {
                    negative += channel(l, i, 0) < 0;
                    emptyInside += channel(l, i, 3) == 0;
                }
            }
            EXPECT_GT(differ, 0) << blendOpName(op) << " format " << static_cast<int>(format);
            EXPECT_GT(emptyInside, 0) << blendOpName(op);
            if (format != PixelFormat::Rgba8) {
                EXPECT_GT(negative, 0) << blendOpName(op);
            }
        }
}

// Active rectangles only shrink what travels; rle never sends more than the raw rectangles
// plus its 8-byte records; empty layers send nothing.
TEST(Strategies, BytesFollowTheOptions) {
    const Communicator comm(MPI_COMM_WORLD);
    Layout c{48, 40, PixelFormat::Rgba8, true, false, 77};
    auto bytesOf = [&](const CompositeOptions& o, bool empty) {
        Frame image = makeLayer(c, comm.rank());
        if (empty) image.active = {};
        CompositeStats st;
        composite(comm, image, makeOrder(c.seed, comm.size()), {}, o, &st);
        return st.bytesSent;
    };
    CompositeOptions full;
    full.activeRects = false;
    CompositeOptions active;
    EXPECT_LE(bytesOf(active, false), bytesOf(full, false));
    EXPECT_EQ(bytesOf(active, true), 0);
    CompositeOptions rle;
    rle.rle = true;
    EXPECT_EQ(bytesOf(rle, true), 0);
    if (comm.size() == 1) {
        EXPECT_EQ(bytesOf(full, false), 0);
    }
}

TEST(Strategies, RoundFactorsMultiplyToTheSurvivors) {
    for (int n = 1; n <= 64; ++n)
        for (Strategy s :
             {Strategy::BinarySwap, Strategy::BinarySwap23, Strategy::RadixK, Strategy::DirectSend})
            for (int k : {2, 3, 4, 8}) {
                CompositeOptions o;
                o.strategy = s;
                o.radixK = k;
                int folded = -1;
                const std::vector<int> f = roundFactors(o, n, &folded);
                const int product = std::accumulate(f.begin(), f.end(), 1, std::multiplies<>());
                EXPECT_EQ(product + folded, n) << strategyName(s) << " n=" << n;
                EXPECT_LE(2 * folded, n);
                for (int x : f) EXPECT_GE(x, 2);
            }
}

// Half messages halve the colour bytes on the wire and nothing else: dense rgba32f frames with
// depth, binary swap by messages; the bytes each rank sends are 12 a pixel (8 of colour, 4 of
// depth) against 20, and rounds read in place (the whole machine a node) send no half.
TEST(Strategies, HalfMessagesHalveTheColourBytes) {
    const Communicator comm(MPI_COMM_WORLD);
    ASSERT_GE(comm.size(), 2) << "needs two ranks (ctest runs it at 2 to 9 only)";
    Layout c;
    c.width = 64, c.height = 48, c.dense = true, c.withDepth = true, c.seed = 77;
    const std::vector<int> order = makeOrder(c.seed, comm.size());
    long long sent[2] = {0, 0};
    for (const bool half : {false, true}) {
        Frame image = makeLayer(c, comm.rank());
        CompositeOptions options;
        options.halfMessages = half;
        options.bandBytes = 1 << 30;  // whole messages both ways
        CompositeStats st;
        composite(comm, image, order, {}, options, &st);
        sent[half] = st.bytesSent;
    }
    if (sent[0] > 0) {
        EXPECT_EQ(sent[1] * 20, sent[0] * 12) << "float " << sent[0] << " half " << sent[1];
    }
    // In place, the same frames: no message, so nothing is rounded.
    if (Machines(comm).one()) {
        Frame image = makeLayer(c, comm.rank());
        const Frame before = image;
        CompositeStats st;
        CompositeResult result;
        {
            SharedFrames shared(comm, image);
            CompositeOptions options;
            options.halfMessages = true;
            options.shared = &shared;
            result = composite(comm, image, order, {}, options, &st);
            gatherInPlace(comm, 0, result, image, &shared);
            comm.barrier();
        }
        EXPECT_EQ(st.roundsInPlace, st.rounds);
        if (comm.rank() == 0) {
            std::vector<Frame> layers;
            for (int r : order) layers.push_back(makeLayer(c, r));
            const Verdict v = checkAgainstExact(image, layers, c.op, false);  // the float bound
            EXPECT_EQ(v.outside, 0) << v.first;
        }
    }
}

}  // namespace
}  // namespace kdswap::comp
