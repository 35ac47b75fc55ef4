// IceT against kdswap's serial reference on the same benchmark images: the proof that the
// kdswap/IceT comparison is apples to apples (same operator, same order, same pixels). Every
// rank runs every case and takes part in every collective whatever its checks found.
//
// Inputs are random premultiplied layers rebuilt from (case seed, rank), so rank 0 recomputes
// every rank's layer instead of gathering it; the visibility order is a random permutation of
// the case seed. Outside its active rectangle a layer holds garbage (NaN for float, opaque
// white for rgba8), so any read of it shows in the result.
//
// Tolerances, N layers, u = 2^−24.
//  - rgba32f: IceT blends C = Cf + (1 − αf)·Cb in float like kdswap; by the argument in
//    tests/compositor/compositor_test.cpp any bracketing is within 6u·(N − 1) of the exact
//    composite, so IceT (its tree) and compositeSerial (a chain) differ by at most 12u·(N − 1).
//  - rgba8: IceT blends 8-bit integers, C = Cf + ⌊Cb·(255 − αf)/255⌋, truncating each time.
//    A truncation at one blend lowers that sub-composite's colour and alpha by t_C, t_α ∈ [0, 1)
//    LSB. The final colour depends on them as ∂C/∂C_S = T (the transparency in front, ≤ 1) and
//    ∂C/∂α_S = −T·C_behind ∈ [−1, 0], so it moves by −T·t_C + T·C_behind·t_α ∈ (−1, 1) LSB;
//    the final alpha by −T·(1 − α_behind)·t_α ∈ (−1, 0]. Blends with an inactive or
//    transparent pixel are exact, and a tree of N layers has N − 1 blends: to first order the
//    error is below E1 = N − 1 LSB. The second-order terms (an error times an error) add at most
//    E1²/255 LSB a blend, (N − 1)·E1²/255 in all. The reference is compositeSerial of the same
//    8-bit values as floats (k/255), itself within 6u·(N − 1), plus u/2 for each of the N
//    inputs and the result rounded from k/255 to float.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "compositor/compositor.h"
#include "compositor/icet/icet_compositor.h"

namespace kdswap::comp {
namespace {

constexpr double kUnitRoundoff = 1.0 / (1 << 24);

int worldRank() {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank;
}

int worldSize() {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size;
}

struct Case {
    unsigned seed = 1;
    PixelFormat format = PixelFormat::Rgba32f;
    int width = 61;
    int height = 47;
    IcetSingleImage strategy = IcetSingleImage::BinarySwap;
};

// This rank's active rectangle: sometimes empty, sometimes the whole frame, else random.
Rect randomActive(std::mt19937& rng, int width, int height) {
    int kind = std::uniform_int_distribution<int>(0, 7)(rng);
    if (kind == 0) return {};
    if (kind == 1) return {0, 0, width, height};
    std::uniform_int_distribution<int> xs(0, width), ys(0, height);
    int xa = xs(rng), xb = xs(rng), ya = ys(rng), yb = ys(rng);
    return {std::min(xa, xb), std::min(ya, yb), std::max(xa, xb), std::max(ya, yb)};
}

// The layer of `rank` in case `c`, as a Frame (garbage outside active) and as the
// kdswap Image the reference composites (transparent outside active).
void makeLayer(const Case& c, int rank, Frame* bench, Image* image) {
    std::mt19937 rng(c.seed * 7919u + static_cast<unsigned>(rank) * 104729u + 17u);
    bench->format = c.format;
    bench->width = c.width;
    bench->height = c.height;
    bench->active = randomActive(rng, c.width, c.height);
    bench->color.assign(static_cast<std::size_t>(c.width) * c.height * bytesPerPixel(c.format), 0);
    *image = Image(c.width, c.height);
    image->clear();
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int y = 0; y < c.height; ++y) {
        for (int x = 0; x < c.width; ++x) {
            std::size_t i = static_cast<std::size_t>(y) * c.width + x;
            bool inside = x >= bench->active.x0 && x < bench->active.x1 && y >= bench->active.y0 &&
                          y < bench->active.y1;
            if (c.format == PixelFormat::Rgba8) {
                std::uint8_t* p = &bench->color[4 * i];
                if (!inside) {
                    std::memset(p, 255, 4);
                    continue;
                }
                // Premultiplied: every colour byte at most the alpha byte (IceT's integer
                // blend would overflow otherwise).
                int a = byte(rng);
                p[3] = static_cast<std::uint8_t>(a);
                for (int k = 0; k < 3; ++k)
                    p[k] = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, a)(rng));
                image->at(x, y) = glm::vec4(p[0], p[1], p[2], p[3]) / 255.0f;
            } else {
                float* p = reinterpret_cast<float*>(&bench->color[16 * i]);
                if (!inside) {
                    std::fill(p, p + 4, std::numeric_limits<float>::quiet_NaN());
                    continue;
                }
                float a = unit(rng);
                glm::vec4 v(unit(rng) * a, unit(rng) * a, unit(rng) * a, a);
                std::memcpy(p, &v[0], sizeof v);
                image->at(x, y) = v;
            }
        }
    }
}

std::vector<int> randomOrder(unsigned seed, int size) {
    std::vector<int> order(size);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(seed * 31u + 5u);
    std::shuffle(order.begin(), order.end(), rng);
    return order;
}

// The result's pixel (x, y) as float RGBA.
glm::vec4 pixelOf(const Frame& b, int x, int y) {
    std::size_t i = static_cast<std::size_t>(y) * b.width + x;
    if (b.format == PixelFormat::Rgba8) {
        const std::uint8_t* p = &b.color[4 * i];
        return glm::vec4(p[0], p[1], p[2], p[3]) / 255.0f;
    }
    glm::vec4 v;
    std::memcpy(&v[0], &b.color[16 * i], sizeof v);
    return v;
}

double toleranceFor(PixelFormat format, int n) {
    double floatBound = 12.0 * kUnitRoundoff * (n - 1);
    if (format != PixelFormat::Rgba8) return floatBound;
    // k/255 rounds to float (u/2) for each of the n inputs and for the result.
    floatBound += (n + 1) * kUnitRoundoff;
    double e1 = n - 1;  // LSB, first order
    return (e1 + (n - 1) * e1 * e1 / 255.0) / 255.0 + floatBound;
}

// Runs one case; returns the largest difference from the reference on rank 0 (0 elsewhere)
// and records gtest failures there.
double runCase(const Case& c) {
    int rank = worldRank(), size = worldSize();
    Frame mine;
    Image unused;
    makeLayer(c, rank, &mine, &unused);
    std::vector<int> order = randomOrder(c.seed, size);
    IcetRun run = runIcet(MPI_COMM_WORLD, mine, order, c.strategy, 2, 0);

    EXPECT_TRUE(run.supported);
    EXPECT_EQ(run.frameMs.size(), 2u);
    EXPECT_GE(run.bytesSentPerRank, 0.0);
    EXPECT_EQ(run.phases.count("blend"), 1u);
    if (c.strategy != IcetSingleImage::Best) {
        EXPECT_EQ(run.used, c.strategy);
    }
    if (rank != 0) {
        EXPECT_EQ(run.result.width, 0);
        return 0.0;
    }

    std::vector<Image> frontToBack(size);
    for (int i = 0; i < size; ++i) {
        Frame b;
        makeLayer(c, order[i], &b, &frontToBack[i]);
    }
    Image reference = compositeSerial(frontToBack);

    EXPECT_EQ(run.result.format, c.format);
    EXPECT_EQ(run.result.width, c.width);
    EXPECT_EQ(run.result.height, c.height);
    if (run.result.width != c.width || run.result.height != c.height) return 1.0;
    double tolerance = toleranceFor(c.format, size), worst = 0.0;
    int badPixels = 0;
    for (int y = 0; y < c.height; ++y) {
        for (int x = 0; x < c.width; ++x) {
            glm::vec4 got = pixelOf(run.result, x, y), want = reference.at(x, y);
            for (int k = 0; k < 4; ++k) {
                double d = std::abs(static_cast<double>(got[k]) - want[k]);
                if (!(d <= tolerance)) {  // NaN counts as a failure
                    if (badPixels++ < 3)
                        ADD_FAILURE()
                            << "pixel (" << x << ", " << y << ") channel " << k << ": IceT "
                            << got[k] << ", serial " << want[k] << ", tolerance " << tolerance;
                    d = std::isnan(d) ? 1.0 : d;
                }
                worst = std::max(worst, d);
            }
        }
    }
    EXPECT_EQ(badPixels, 0) << "seed " << c.seed << " format " << static_cast<int>(c.format)
                            << " strategy " << icetSingleImageName(c.strategy);
    return worst;
}

TEST(Icet, MatchesSerialReferenceFloat) {
    double worst = 0.0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        Case c;
        c.seed = seed;
        c.format = PixelFormat::Rgba32f;
        c.strategy = seed % 2 ? IcetSingleImage::BinarySwap : IcetSingleImage::RadixK;
        worst = std::max(worst, runCase(c));
    }
    if (worldRank() == 0)
        std::printf("rgba32f, %d ranks: largest |IceT − serial| %.3g (bound %.3g)\n", worldSize(),
                    worst, toleranceFor(PixelFormat::Rgba32f, worldSize()));
}

TEST(Icet, MatchesSerialReferenceRgba8) {
    double worst = 0.0;
    for (unsigned seed = 11; seed <= 16; ++seed) {
        Case c;
        c.seed = seed;
        c.format = PixelFormat::Rgba8;
        c.strategy = seed % 2 ? IcetSingleImage::BinarySwap : IcetSingleImage::RadixK;
        c.width = 64 + static_cast<int>(seed);
        c.height = 33;
        worst = std::max(worst, runCase(c));
    }
    if (worldRank() == 0)
        std::printf("rgba8, %d ranks: largest |IceT − serial| %.1f/255 (bound %.1f/255)\n",
                    worldSize(), worst * 255, toleranceFor(PixelFormat::Rgba8, worldSize()) * 255);
}

TEST(Icet, BestOfBothStrategies) {
    Case c;
    c.seed = 21;
    c.strategy = IcetSingleImage::Best;
    runCase(c);
}

TEST(Icet, HalfFloatIsUnsupported) {
    Frame b;
    b.format = PixelFormat::Rgba16f;
    b.width = 4;
    b.height = 4;
    b.color.assign(4 * 4 * 8, 0);
    std::vector<int> order(worldSize());
    std::iota(order.begin(), order.end(), 0);
    IcetRun run = runIcet(MPI_COMM_WORLD, b, order, IcetSingleImage::BinarySwap, 1);
    EXPECT_FALSE(run.supported);
    EXPECT_FALSE(run.unsupportedReason.empty());
}

}  // namespace
}  // namespace kdswap::comp
