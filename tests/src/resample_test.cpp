// The brick resampler: linear fields are reproduced exactly (to float rounding) at every
// resolution, up and down, for every brick of k-d trees of 2–8 ranks including the boundary
// bricks; neighbouring bricks agree on their shared faces within a tolerance derived from the
// filters; native mode returns the voxels; NaN spreads only where a NaN voxel contributes.
#include "src/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>

#include "src/kd_tree.h"
#include "src/log.h"

namespace kdswap {
namespace {

using Field = std::function<double(glm::dvec3)>;

VolumeRegion sampleField(const Box3i& box, const Field& f) {
    VolumeRegion r;
    r.box = box;
    for (int z = box.lo.z; z < box.hi.z; ++z)
        for (int y = box.lo.y; y < box.hi.y; ++y)
            for (int x = box.lo.x; x < box.hi.x; ++x)
                r.values.push_back(static_cast<float>(f(glm::dvec3(x, y, z))));
    return r;
}

glm::dvec3 samplePosition(const ResampledBrick& b, glm::ivec3 i) {
    glm::dvec3 p;
    for (int a = 0; a < 3; ++a)
        p[a] = b.dims[a] == 1
                   ? b.indexDomain.lo[a]
                   : b.indexDomain.lo[a] +
                         i[a] * (b.indexDomain.hi[a] - b.indexDomain.lo[a]) / (b.dims[a] - 1);
    return p;
}

// Trilinear interpolation of the brick's grid at index-space point p (inside its domain).
double trilinear(const ResampledBrick& b, glm::dvec3 p) {
    glm::dvec3 u;
    glm::ivec3 i0;
    for (int a = 0; a < 3; ++a) {
        const double w = b.indexDomain.hi[a] - b.indexDomain.lo[a];
        const double g = w > 0 ? (p[a] - b.indexDomain.lo[a]) / w * (b.dims[a] - 1) : 0.0;
        i0[a] = std::clamp(static_cast<int>(std::floor(g)), 0, b.dims[a] - 2);
        u[a] = g - i0[a];
    }
    auto at = [&](int x, int y, int z) {
        return static_cast<double>(
            b.values[(static_cast<std::size_t>(z) * b.dims.y + y) * b.dims.x + x]);
    };
    double v = 0;
    for (int c = 0; c < 8; ++c) {
        const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
        v += (dx ? u.x : 1 - u.x) * (dy ? u.y : 1 - u.y) * (dz ? u.z : 1 - u.z) *
             at(i0.x + dx, i0.y + dy, i0.z + dz);
    }
    return v;
}

ResampledBrick resampleLeaf(const KdTree& tree, int leaf, const BrickResolution& res,
                            const Field& f, Brick* brickOut = nullptr) {
    const int ghost = ghostWidth(tree.leafBox(leaf), res);
    const Brick brick = tree.brick(leaf, ghost);
    if (brickOut) *brickOut = brick;
    return resampleBrick(sampleField(brick.ghosted, f), brick, tree.dims(), res);
}

// Float accumulation: each of the three passes sums at most 4·(2R+1) products whose
// |weights| sum to at most ~1.5 (extension and Catmull–Rom lobes), so the rounding error is
// below 3·60·ε·1.5·M ≈ 3e-5·M for R ≤ 7, M the largest |f| involved; 1e-4·M leaves margin.
TEST(Resample, LinearFieldsAreReproducedExactly) {
    struct Case {
        glm::ivec3 dims;
        int res;
    };
    const Case cases[] = {{{41, 41, 41}, 64}, {{41, 41, 41}, 16}, {{91, 109, 91}, 24},
                          {{45, 54, 45}, 7},  {{12, 1, 9}, 5},    {{20, 17, 3}, 33}};
    const glm::dvec4 c{0.7, -1.3, 0.4, 5.0};
    const Field f = [&](glm::dvec3 p) { return c.x * p.x + c.y * p.y + c.z * p.z + c.w; };
    for (const Case& k : cases) {
        const double m = std::abs(c.w) + glm::dot(glm::abs(glm::dvec3(c)), glm::dvec3(k.dims + 8));
        for (int n = 2; n <= 8; ++n) {
            if (k.dims.y == 1 && n > 4) continue;
            const KdTree tree(k.dims, n);
            for (int leaf = 0; leaf < n; ++leaf) {
                const ResampledBrick b = resampleLeaf(tree, leaf, {false, k.res}, f);
                ASSERT_EQ(b.dims, glm::ivec3(k.res));
                double worst = 0;
                for (int z = 0; z < b.dims.z; ++z)
                    for (int y = 0; y < b.dims.y; ++y)
                        for (int x = 0; x < b.dims.x; ++x) {
                            const double want = f(samplePosition(b, {x, y, z}));
                            const float got =
                                b.values[(static_cast<std::size_t>(z) * b.dims.y + y) * b.dims.x +
                                         x];
                            worst = std::max(worst, std::abs(got - want));
                        }
                EXPECT_LE(worst, 1e-4 * m) << k.dims.x << "x" << k.dims.y << "x" << k.dims.z
                                           << " res " << k.res << " n " << n << " leaf " << leaf;
            }
        }
    }
}

TEST(Resample, TextureDomainIsTheOwnedRegionPlusItsMargin) {
    // The owned region [lo − ½, hi − ½] grown by kTextureMargin = 2.5 voxels: [lo − 3, hi + 2].
    const KdTree tree({30, 20, 10}, 4);
    for (int leaf = 0; leaf < 4; ++leaf) {
        const Brick b = tree.brick(leaf, 3);
        const Box3d d = textureIndexDomain(b, tree.dims());
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(d.lo[a], std::max(0.0, b.owned.lo[a] - 3.0));
            EXPECT_EQ(d.hi[a], std::min(tree.dims()[a] - 1.0, b.owned.hi[a] + 2.0));
        }
    }
    EXPECT_EQ(ghostWidth({{0, 0, 0}, {100, 100, 100}}, {true, 0}), 3);
    EXPECT_EQ(ghostWidth({{0, 0, 0}, {100, 100, 100}}, {false, 256}), 5);  // upsampling
    // (100 + 5)/15 = 7 source voxels per sample: σ = 3.5, radius ⌈3σ⌉ = 11.
    EXPECT_EQ(ghostWidth({{0, 0, 0}, {100, 30, 30}}, {false, 16}), 5 + 11);
}

TEST(Resample, NativeModeKeepsTheVoxels) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    const glm::ivec3 dims{13, 11, 9};
    std::vector<double> noise(static_cast<std::size_t>(dims.x) * dims.y * dims.z);
    for (double& v : noise) v = u(rng);
    const Field f = [&](glm::dvec3 p) {
        const glm::ivec3 i(p);
        return noise[(static_cast<std::size_t>(i.z) * dims.y + i.y) * dims.x + i.x];
    };
    for (int n = 1; n <= 6; ++n) {
        const KdTree tree(dims, n);
        for (int leaf = 0; leaf < n; ++leaf) {
            Brick brick;
            const ResampledBrick b = resampleLeaf(tree, leaf, {true, 0}, f, &brick);
            // The texture domain: the owned voxels, 3 below and 2 above (kTextureMargin).
            const glm::ivec3 lo = glm::max(brick.owned.lo - 3, glm::ivec3(0));
            const glm::ivec3 hi = glm::min(brick.owned.hi + 2, dims - 1);
            EXPECT_EQ(b.dims, hi - lo + 1);
            EXPECT_EQ(b.indexDomain.lo, glm::dvec3(lo));
            EXPECT_EQ(b.indexDomain.hi, glm::dvec3(hi));
            for (int z = 0; z < b.dims.z; ++z)
                for (int y = 0; y < b.dims.y; ++y)
                    for (int x = 0; x < b.dims.x; ++x)
                        ASSERT_EQ(
                            b.values[(static_cast<std::size_t>(z) * b.dims.y + y) * b.dims.x + x],
                            static_cast<float>(f(glm::dvec3(lo + glm::ivec3(x, y, z)))));
        }
    }
    // A one-voxel axis: its sample twice over a zero-width domain.
    const KdTree flat({6, 1, 5}, 2);
    const ResampledBrick b =
        resampleLeaf(flat, 0, {true, 0}, [](glm::dvec3 p) { return p.x + 10 * p.z; });
    EXPECT_EQ(b.dims.y, 2);
    EXPECT_EQ(b.indexDomain.lo.y, b.indexDomain.hi.y);
    for (std::size_t i = 0; i < b.values.size(); i += 2 * b.dims.x)  // the duplicate rows agree
        for (int x = 0; x < b.dims.x; ++x) EXPECT_EQ(b.values[i + x], b.values[i + b.dims.x + x]);
}

// f = Σ_a sin(ω_a·p_a) with ω_a = m_a·π/(N_a − 1): odd about both edges, so the antisymmetric
// extension continues it exactly and the error analysis below holds up to the boundary.
// Per axis, a brick's grid holds A·sin(ω t_k) up to A·E_CR(ω), where A = Σ_k w_k cos(ωk) is
// the discrete Gaussian's response (1 without prefilter) and E_CR the largest
// |Σ_m c_m(u) e^{iω(m−1)} − e^{iωu}| over u ∈ [0,1] (Catmull–Rom on a sinusoid). Trilinear
// sampling of the grid at p is therefore within Σ_a A_a·E_CR(ω_a) (+ float rounding) of the
// prediction P(p) = Σ_a A_a·lerp_a(sin(ω_a t_k)), which the test computes from the brick's own
// grid positions. Two bricks then differ by at most |P1 − P2| + both bounds.
double catmullRomError(double omega) {
    double worst = 0;
    for (int s = 0; s <= 200; ++s) {
        const double u = s / 200.0, u2 = u * u, u3 = u2 * u;
        const double c[4] = {0.5 * (-u3 + 2 * u2 - u), 0.5 * (3 * u3 - 5 * u2 + 2),
                             0.5 * (-3 * u3 + 4 * u2 + u), 0.5 * (u3 - u2)};
        std::complex<double> h = 0;
        for (int m = 0; m < 4; ++m) h += c[m] * std::polar(1.0, omega * (m - 1));
        worst = std::max(worst, std::abs(h - std::polar(1.0, omega * u)));
    }
    return worst;
}

double gaussianResponse(double factor, double omega) {
    if (factor <= 1.0) return 1.0;
    const double sigma = factor / 2;
    const int radius = static_cast<int>(std::ceil(1.5 * factor));
    double sum = 0, response = 0;
    for (int k = -radius; k <= radius; ++k) {
        const double w = std::exp(-k * k / (2 * sigma * sigma));
        sum += w;
        response += w * std::cos(omega * k);
    }
    return response / sum;
}

TEST(Resample, NeighbouringBricksAgreeOnTheirSharedFaces) {
    const glm::ivec3 dims{41, 37, 45};
    const glm::dvec3 omega = glm::dvec3(2, 1, 3) * M_PI / glm::dvec3(dims - 1);
    const Field sine = [&](glm::dvec3 p) {
        return std::sin(omega.x * p.x) + std::sin(omega.y * p.y) + std::sin(omega.z * p.z);
    };
    const Field linear = [](glm::dvec3 p) { return 0.3 * p.x - 0.2 * p.y + 0.1 * p.z + 2; };
    for (int res : {12, 64}) {
        for (int n = 2; n <= 8; ++n) {
            const KdTree tree(dims, n);
            std::vector<ResampledBrick> s, l;
            std::vector<Brick> bricks(static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i) {
                s.push_back(resampleLeaf(tree, i, {false, res}, sine,
                                         &bricks[static_cast<std::size_t>(i)]));
                l.push_back(resampleLeaf(tree, i, {false, res}, linear));
            }
            // A brick's prediction P(p) and its bound Σ_a A_a·E_CR(ω_a) + rounding.
            auto predict = [&](const ResampledBrick& b, glm::dvec3 p, double* bound) {
                double value = 0;
                *bound = 3e-5 * 3;  // float rounding of values of size ≤ 3
                for (int a = 0; a < 3; ++a) {
                    const double width = b.indexDomain.hi[a] - b.indexDomain.lo[a];
                    const double h = width / (res - 1);
                    const double response = gaussianResponse(h, omega[a]);
                    const double g = (p[a] - b.indexDomain.lo[a]) / h;
                    const int k = std::clamp(static_cast<int>(std::floor(g)), 0, res - 2);
                    const double u = g - k;
                    const double t0 = b.indexDomain.lo[a] + k * h, t1 = t0 + h;
                    value += response *
                             ((1 - u) * std::sin(omega[a] * t0) + u * std::sin(omega[a] * t1));
                    *bound += response * catmullRomError(omega[a]);
                }
                return value;
            };
            int faces = 0;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const Brick& bi = bricks[static_cast<std::size_t>(i)];
                    const Brick& bj = bricks[static_cast<std::size_t>(j)];
                    for (int a = 0; a < 3; ++a) {
                        if (bi.owned.hi[a] != bj.owned.lo[a]) continue;
                        const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
                        const Box3d ri = bi.ownedIndexRegion, rj = bj.ownedIndexRegion;
                        const double lo1 = std::max(ri.lo[b1], rj.lo[b1]),
                                     hi1 = std::min(ri.hi[b1], rj.hi[b1]);
                        const double lo2 = std::max(ri.lo[b2], rj.lo[b2]),
                                     hi2 = std::min(ri.hi[b2], rj.hi[b2]);
                        if (lo1 >= hi1 || lo2 >= hi2) continue;
                        ++faces;
                        double worstSine = 0, worstLinear = 0, worstRatio = 0;
                        for (int u = 0; u <= 8; ++u)
                            for (int v = 0; v <= 8; ++v) {
                                glm::dvec3 p;
                                p[a] = ri.hi[a];
                                p[b1] = lo1 + (hi1 - lo1) * u / 8;
                                p[b2] = lo2 + (hi2 - lo2) * v / 8;
                                const ResampledBrick& si = s[static_cast<std::size_t>(i)];
                                const ResampledBrick& sj = s[static_cast<std::size_t>(j)];
                                double boundI, boundJ;
                                const double pi = predict(si, p, &boundI);
                                const double pj = predict(sj, p, &boundJ);
                                const double ti = trilinear(si, p), tj = trilinear(sj, p);
                                EXPECT_LE(std::abs(ti - pi), boundI) << "brick " << i;
                                EXPECT_LE(std::abs(tj - pj), boundJ) << "brick " << j;
                                const double diff = std::abs(ti - tj);
                                const double tol = std::abs(pi - pj) + boundI + boundJ;
                                worstSine = std::max(worstSine, diff);
                                worstRatio = std::max(worstRatio, diff / tol);
                                EXPECT_LE(diff, tol)
                                    << "res " << res << " n " << n << " bricks " << i << "," << j;
                                worstLinear = std::max(
                                    worstLinear,
                                    std::abs(trilinear(l[static_cast<std::size_t>(i)], p) -
                                             trilinear(l[static_cast<std::size_t>(j)], p)));
                            }
                        if (std::getenv("KDSWAP_DEBUG"))
                            std::printf("res %d n %d %d,%d sine %.2e (%.2f of tol) lin %.2e\n", res,
                                        n, i, j, worstSine, worstRatio, worstLinear);
                        EXPECT_LE(worstLinear, 1e-4 * 30)
                            << "res " << res << " n " << n << " bricks " << i << "," << j;
                    }
                }
            EXPECT_GE(faces, n - 1);
        }
    }
}

TEST(Resample, NaNSpreadsOnlyWhereItContributes) {
    const glm::ivec3 dims{21, 21, 21};
    const glm::ivec3 bad{10, 10, 10};
    const Field f = [&](glm::dvec3 p) {
        return glm::ivec3(p) == bad ? std::numeric_limits<double>::quiet_NaN() : p.x + p.y;
    };
    const KdTree tree(dims, 1);
    const ResampledBrick b = resampleLeaf(tree, 0, {false, 31}, f);  // upsampling: no prefilter
    // A Catmull–Rom tap at distance d from the sample has a non-zero weight iff |d| < 2 and d
    // is not a non-zero integer.
    auto contributes = [](double d) {
        return std::abs(d) < 2 && (d == 0 || std::abs(d - std::round(d)) > 1e-9);
    };
    int nans = 0;
    for (int z = 0; z < b.dims.z; ++z)
        for (int y = 0; y < b.dims.y; ++y)
            for (int x = 0; x < b.dims.x; ++x) {
                const glm::dvec3 p = samplePosition(b, {x, y, z});
                const bool expectNaN = contributes(p.x - bad.x) && contributes(p.y - bad.y) &&
                                       contributes(p.z - bad.z);
                const float v =
                    b.values[(static_cast<std::size_t>(z) * b.dims.y + y) * b.dims.x + x];
                ASSERT_EQ(std::isnan(v), expectNaN) << x << "," << y << "," << z;
                nans += expectNaN;
            }
    EXPECT_GT(nans, 0);
    EXPECT_TRUE(std::isfinite(b.minValue) && std::isfinite(b.maxValue));
    EXPECT_NEAR(b.minValue, 0.0f, 1e-4);
    EXPECT_NEAR(b.maxValue, 40.0f, 1e-3);
}

}  // namespace
}  // namespace kdswap

namespace kdswap {
namespace {

// Resampling through a volume's own transform (resampleOnto): the world field a volume's
// voxels sample comes back at the texels of a brick of another grid, a linear one exactly (to
// float rounding, the bound above), through a rotation with a mirror, up and down; texels
// whose world point lies outside the volume's box are NaN.
TEST(ResampleOnto, LinearWorldFieldsAreReproducedThroughARotatedMirroredGrid) {
    const auto f = [](glm::dvec3 w) { return 0.5 * w.x - 1.25 * w.y + 2.0 * w.z + 3.0; };
    VolumeInfo volume;
    volume.dims = {23, 19, 17};
    volume.spacing = {1.0, 1.5, 0.75};
    volume.origin = {4.0, -2.0, 1.0};
    // Rz(0.4)·Rx(0.3)·diag(−1, 1, 1): not symmetric, so its inverse is not itself.
    const double c = std::cos(0.4), s = std::sin(0.4), ct = std::cos(0.3), st = std::sin(0.3);
    const glm::dmat3 rz(glm::dvec3(c, s, 0.0), glm::dvec3(-s, c, 0.0), glm::dvec3(0.0, 0.0, 1.0));
    const glm::dmat3 rx(glm::dvec3(1.0, 0.0, 0.0), glm::dvec3(0.0, ct, st),
                        glm::dvec3(0.0, -st, ct));
    volume.direction =
        rz * rx * glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    VolumeInfo grid = volume;  // a scene grid that covers it, axis-aligned
    grid.direction = glm::dmat3(1.0);
    const Box3d world = volume.worldBox();
    grid.origin = world.lo;
    grid.spacing = glm::dvec3(0.9);
    grid.dims = glm::ivec3(glm::ceil(world.extent() / 0.9)) + 1;
    const auto valueAt = [&](glm::ivec3 i) { return f(volume.worldFromIndex(glm::dvec3(i))); };
    for (const BrickResolution res :
         {BrickResolution{true, 0}, BrickResolution{false, 12}, BrickResolution{false, 40}}) {
        const KdTree tree(grid.dims, 3);
        for (int leaf = 0; leaf < 3; ++leaf) {
            const Brick brick = tree.brick(leaf, ghostWidth(tree.leafBox(leaf), res));
            const TextureLayout layout = textureLayout(brick, grid.dims, res);
            const Box3i read = sourceRegion(volume, layout, grid, false);
            VolumeRegion data;
            data.box = read;
            for (int z = read.lo.z; z < read.hi.z; ++z)
                for (int y = read.lo.y; y < read.hi.y; ++y)
                    for (int x = read.lo.x; x < read.hi.x; ++x)
                        data.values.push_back(static_cast<float>(valueAt({x, y, z})));
            const ResampledBrick out = resampleOnto(data, volume, layout, grid, false);
            ASSERT_EQ(out.dims, layout.dims);
            int inside = 0, outside = 0;
            std::size_t o = 0;
            for (int z = 0; z < out.dims.z; ++z)
                for (int y = 0; y < out.dims.y; ++y)
                    for (int x = 0; x < out.dims.x; ++x, ++o) {
                        const glm::dvec3 w = grid.worldFromIndex(samplePosition(out, {x, y, z}));
                        const glm::dvec3 p = volume.indexFromWorld(w);
                        const bool in =
                            glm::all(glm::greaterThanEqual(p, glm::dvec3(-1e-9))) &&
                            glm::all(glm::lessThanEqual(p, glm::dvec3(volume.dims - 1) + 1e-9));
                        const float v = out.values[o];
                        if (in) {
                            ++inside;
                            ASSERT_NEAR(v, f(w), 1e-4 * 60)
                                << "texel " << x << "," << y << "," << z;
                        }
                        if (!in &&
                            (glm::any(glm::lessThan(p, glm::dvec3(-1e-3))) ||
                             glm::any(glm::greaterThan(p, glm::dvec3(volume.dims - 1) + 1e-3)))) {
                            ++outside;
                            ASSERT_TRUE(std::isnan(v)) << "texel " << x << "," << y << "," << z;
                        }
                    }
            EXPECT_GT(inside, 0);
            EXPECT_GT(outside, 0);  // the rotated box leaves corners of the scene grid empty
        }
    }
}

// A volume on the scene grid itself gives resampleBrick's texels whichever path resamples it,
// and a label map takes the nearest voxel's value: only values that occur in the volume.
TEST(ResampleOnto, AgreesWithTheSeparablePathAndLabelsStayLabels) {
    VolumeInfo volume;
    volume.dims = {20, 14, 11};
    volume.spacing = {1.0, 2.0, 1.5};
    const auto f = [](glm::dvec3 i) { return std::sin(0.7 * i.x) + std::cos(0.5 * i.y) * i.z; };
    const KdTree tree(volume.dims, 4);
    for (const BrickResolution res : {BrickResolution{true, 0}, BrickResolution{false, 16}}) {
        for (int leaf = 0; leaf < 4; ++leaf) {
            Brick brick;
            const ResampledBrick want = resampleLeaf(tree, leaf, res, f, &brick);
            const TextureLayout layout = textureLayout(brick, volume.dims, res);
            EXPECT_EQ(layout.dims, want.dims);
            const Box3i read = sourceRegion(volume, layout, volume, false);
            const ResampledBrick got =
                resampleOnto(sampleField(read, f), volume, layout, volume, false);
            ASSERT_EQ(got.values.size(), want.values.size());
            // Native: the same voxels; resampled: the same filters in another order of sums.
            const double bound = res.native ? 0.0 : 1e-4 * 12;
            for (std::size_t i = 0; i < got.values.size(); ++i)
                ASSERT_NEAR(got.values[i], want.values[i], bound) << i;
        }
    }
    const auto labels = [](glm::dvec3 i) { return std::floor(i.x / 3) + 10 * std::floor(i.y / 4); };
    const Brick brick = tree.brick(1, 4);
    const TextureLayout layout = textureLayout(brick, volume.dims, BrickResolution{false, 33});
    const Box3i read = sourceRegion(volume, layout, volume, true);
    const ResampledBrick got =
        resampleOnto(sampleField(read, labels), volume, layout, volume, true);
    for (float v : got.values) {
        ASSERT_FALSE(std::isnan(v));
        EXPECT_EQ(v, std::floor(v));
        const int x = static_cast<int>(v) % 10, y = static_cast<int>(v) / 10;
        EXPECT_TRUE(x >= 0 && x <= 6 && y >= 0 && y <= 3) << v;
    }
}

}  // namespace
}  // namespace kdswap
