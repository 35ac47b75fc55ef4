// Tests of the benchmark engine (compositor/strategies.h): every strategy and message option,
// every pixel format, with and without depth, on sparse and dense layers in random visibility
// orders, against the exact (double) front-to-back composite of the same quantised layers and
// against compositeSerial. Every rank takes part in every composite whatever its checks found.
//
// Tolerances, derived as in compositor_test.cpp: if one over rounds each output channel by at
// most r, the colour-plus-alpha error M = e_C + e_α of any bracketing of N layers grows by at
// most 2r per blend (M_out ≤ M_f + M_b + 2r since Cb ≤ αb), so every channel is within
// 2r·(N − 1) of the exact composite.
//  - rgba32f: r = 3u (u = 2^−24: 1 − αf, the product, the sum).
//  - rgba16f: the float over (3u) then rounding to half, ≤ 2^−12 for values in [0, 1]:
//    r = 2^−12 + 3u.
//  - rgba8: the integer over rounds once to the nearest step, r = 0.5/255, so the bound is
//    (N − 1)/255; for two layers that is the issue's ±1/255.
// Depth is a min: exact.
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

#include "compositor/pixel_kernels.h"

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
};

// Rank `rank`'s layer: premultiplied (colour ≤ alpha) with transparent runs inside the
// active rectangle, poison outside it (NaN / 255 bytes, depth −1) so that any read shows.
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
            if (unit(rng) < 0.1f) run = !run;  // transparent runs for the encoder
            const float pick = unit(rng);
            const float a = run ? 0.0f : pick < 0.1f ? 1.0f : unit(rng);
            f.at(x, y) =
                run ? glm::vec4(0.0f) : glm::vec4(a * unit(rng), a * unit(rng), a * unit(rng), a);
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

// Largest channel error of `result` against the exact composite of `layers` (front first);
// NaN counts as infinite. Also counts depth mismatches against the exact min.
double errorAgainstExact(const Frame& result, const std::vector<Frame>& layers,
                         long long* depthBad) {
    const Image r = toImage(result);
    std::vector<Image> f;
    for (Frame l : layers) {
        clearOutsideActive(l);
        f.push_back(toImage(l));
    }
    double worst = 0.0;
    *depthBad = 0;
    const std::size_t n = static_cast<std::size_t>(r.width()) * r.height();
    for (std::size_t i = 0; i < n; ++i) {
        double acc[4] = {0, 0, 0, 0};
        float z = kNoDepth;
        for (const Image& l : f) {
            const double t = 1.0 - acc[3];
            for (int k = 0; k < 4; ++k) acc[k] += t * l.rgba()[i][k];
            if (l.hasDepth()) z = std::min(z, l.depth()[i]);
        }
        for (int k = 0; k < 4; ++k) {
            const double d = std::abs(acc[k] - double(r.rgba()[i][k]));
            if (!(d <= worst)) worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
        }
        if (r.hasDepth()) *depthBad += r.depth()[i] != z;
    }
    return worst;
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
        }
    return configs;
}

TEST(Strategies, EveryStrategyAndOptionMatchesTheReference) {
    const Communicator comm(MPI_COMM_WORLD);
    const int sizes[][2] = {{37, 23}, {64, 48}, {1, 1}, {101, 7}, {16, 33}};
    const PixelFormat formats[] = {PixelFormat::Rgba8, PixelFormat::Rgba16f, PixelFormat::Rgba32f};
    unsigned seed = 1;
    int index = 0;
    double worstRatio = 0.0;
    for (const Config& config : allConfigs())
        for (PixelFormat format : formats) {
            ++index;
            Layout c;
            c.width = sizes[index % 5][0];
            c.height = sizes[index % 5][1];
            c.format = format;
            c.withDepth = (index / 3) % 2 == 1;
            c.dense = index % 7 == 0;
            c.seed = seed++;
            Frame image = makeLayer(c, comm.rank());
            const std::vector<int> order = makeOrder(c.seed, comm.size());
            CompositeStats st;
            const Rect region = composite(comm, image, order, {}, config.options, &st).region;
            std::vector<Rect> regions(comm.size());
            comm.allGather(&region, sizeof region, regions.data());
            const Frame gathered = gatherBench(comm, 0, region, image);
            long long sums[2] = {0, 0}, mine[2] = {st.bytesSent, st.bytesReceived};
            MPI_Allreduce(mine, sums, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
            const std::string what =
                config.name + " " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                " format=" + std::to_string(static_cast<int>(format)) +
                " depth=" + std::to_string(c.withDepth) + " dense=" + std::to_string(c.dense) +
                " ranks=" + std::to_string(comm.size());
            EXPECT_EQ(sums[0], sums[1]) << what;
            long long area = 0;
            for (const Rect& r : regions) area += r.area();
            EXPECT_EQ(area, static_cast<long long>(c.width) * c.height) << what;
            if (comm.rank() != 0) continue;
            std::vector<Frame> layers;
            for (int r : order) layers.push_back(makeLayer(c, r));
            const double bound = 2.0 * roundingOf(format) * std::max(1, comm.size() - 1);
            long long depthBad = 0;
            const double error = errorAgainstExact(gathered, layers, &depthBad);
            EXPECT_LE(error, bound) << what;
            EXPECT_EQ(depthBad, 0) << what;
            const Frame serial = compositeSerial(layers);
            const double serialError = errorAgainstExact(serial, layers, &depthBad);
            EXPECT_LE(serialError, bound) << what;
            EXPECT_EQ(depthBad, 0) << what;
            worstRatio = std::max(worstRatio, error / bound);
        }
    if (comm.rank() == 0)
        std::printf("strategies at %d ranks: worst error / bound %.3g\n", comm.size(), worstRatio);
}

// The same against the exact composite with the frames in a shared window: rounds among ranks
// of one (pretend) node read in place, the others send messages, and with delivery the last
// round writes into rank 0's frame; gathered in place onto rank 0. Node sizes 1 (all messages),
// 2 and 3 (mixed rounds, nodes of unequal luck in the order) and the whole machine.
TEST(Strategies, InPlaceRoundsMatchTheReference) {
    const Communicator comm(MPI_COMM_WORLD);
    const PixelFormat formats[] = {PixelFormat::Rgba8, PixelFormat::Rgba16f, PixelFormat::Rgba32f};
    unsigned seed = 500;
    int index = 0;
    for (const Config& config : allConfigs()) {
        if (config.options.rle || config.options.lz4) continue;  // message encodings
        for (PixelFormat format : formats)
            for (int nodeSize : {0, 1, 2, 3}) {
                ++index;
                Layout c;
                c.width = 29 + index % 11;
                c.height = 17 + index % 13;
                c.format = format;
                c.withDepth = index % 2 == 1;
                c.dense = index % 5 == 0;
                c.seed = seed++;
                Frame image = makeLayer(c, comm.rank());
                const std::vector<int> order = makeOrder(c.seed, comm.size());
                CompositeStats st;
                CompositeResult result;
                {
                    SharedFrames shared(comm, image, nodeSize);
                    CompositeOptions o = config.options;
                    o.shared = &shared;
                    o.deliverTo = index % 3 == 0 ? -1 : 0;
                    result = composite(comm, image, order, {}, o, &st);
                    gatherInPlace(comm, 0, result, image, &shared);
                    comm.barrier();  // nobody reads a frame any more
                    // Every rank reads its partners in place when the whole machine is a node.
                    if (nodeSize == 0) {
                        EXPECT_EQ(st.roundsInPlace, st.rounds);
                    }
                    if (nodeSize == 1) {
                        EXPECT_EQ(st.roundsInPlace, 0);
                    }
                    // ... and then delivers every piece but the root's into the root's frame.
                    if (nodeSize == 0 && o.deliverTo == 0 && comm.rank() != 0 &&
                        !result.region.empty()) {
                        EXPECT_TRUE(result.delivered);
                    }
                }
                long long sums[2] = {0, 0}, mine[2] = {st.bytesSent, st.bytesReceived};
                MPI_Allreduce(mine, sums, 2, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
                const std::string what = config.name + " node-size=" + std::to_string(nodeSize) +
                                         " format=" + std::to_string(static_cast<int>(format)) +
                                         " depth=" + std::to_string(c.withDepth) +
                                         " dense=" + std::to_string(c.dense) +
                                         " ranks=" + std::to_string(comm.size());
                EXPECT_EQ(sums[0], sums[1]) << what;
                if (comm.rank() != 0) continue;
                std::vector<Frame> layers;
                for (int r : order) layers.push_back(makeLayer(c, r));
                const double bound = 2.0 * roundingOf(format) * std::max(1, comm.size() - 1);
                long long depthBad = 0;
                EXPECT_LE(errorAgainstExact(image, layers, &depthBad), bound) << what;
                EXPECT_EQ(depthBad, 0) << what;
                EXPECT_FALSE(image.color.lent()) << what;  // given back with the window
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
    EXPECT_LE(worst16, roundingOf(PixelFormat::Rgba16f));
}

TEST(PixelKernels, HalfConversionRoundTripsAndRoundsToNearestEven) {
    for (int h = 0; h < 0x7c00; ++h)  // every finite non-negative half
        EXPECT_EQ(floatToHalf(halfToFloat(static_cast<std::uint16_t>(h))), h);
    EXPECT_EQ(floatToHalf(1.0f + 1.0f / 2048), floatToHalf(1.0f));  // tie → even
    EXPECT_EQ(floatToHalf(1.0f + 3.0f / 2048), 0x3c02);             // tie → even (up)
    EXPECT_EQ(floatToHalf(1e6f), 0x7c00);
}

}  // namespace
}  // namespace kdswap::comp
