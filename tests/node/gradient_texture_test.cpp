// The gradient texture, built by the GPU and read back, against closed forms and brute force
// on the CPU (nothing shared with the compute shader): a linear field's
// gradient comes out exact (to the half float's precision) at every interior texel, for a step
// of one texel and for a step of one voxel on an upsampled brick; the edge texels clamp as
// GL_CLAMP_TO_EDGE does; trilinear filtering of the texels equals the central difference of the
// trilinearly filtered brick one texel either way (what lets one fetch replace six); a NaN texel
// clears w exactly at the texels whose differences reach it; the scale is a power of two that
// keeps every stored component within ±2^15, and a gradient a million times smaller than the
// largest keeps the half float's 11 significant bits.
#include "node/gradient_texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "node/volume_renderer.h"

namespace kdswap::node {
namespace {

// A brick of `dims` texels, `texelsPerVoxel` to a voxel of the volume along each axis.
template <typename F>
ResampledBrick makeBrick(glm::ivec3 dims, F value, glm::dvec3 texelsPerVoxel = glm::dvec3(1.0)) {
    ResampledBrick b;
    b.dims = dims;
    b.indexDomain = {glm::dvec3(0.0), glm::dvec3(dims - 1) / texelsPerVoxel};
    b.ownedIndexRegion = b.indexDomain;
    b.minValue = std::numeric_limits<float>::max();
    b.maxValue = std::numeric_limits<float>::lowest();
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const float v = value(glm::ivec3(x, y, z));
                b.values.push_back(v);
                if (std::isfinite(v)) {
                    b.minValue = std::min(b.minValue, v);
                    b.maxValue = std::max(b.maxValue, v);
                }
            }
    return b;
}

VolumeRenderer& renderer() {
    static VolumeRenderer r;
    return r;
}

// The brick's gradient texels as the renderer builds them, for a volume of `spacing`.
struct Built {
    std::vector<glm::vec4> texels;
    float scale = 1.0f;
};
Built build(const ResampledBrick& b, glm::dvec3 spacing) {
    VolumeInfo info;
    info.dims = glm::ivec3(glm::round(b.indexDomain.hi)) + 1;
    info.spacing = spacing;
    renderer().setBrick(b, info);
    return {renderer().gradientTexels(), gradientSteps(b, spacing).scale};
}

std::size_t indexOf(glm::ivec3 p, glm::ivec3 d) {
    return (static_cast<std::size_t>(p.z) * d.y + p.y) * d.x + p.x;
}

// Trilinear filtering of texels at texel coordinate c (texel centres at integers), clamped to
// the edge as GL_CLAMP_TO_EDGE does.
template <typename T, typename At>
T trilinear(glm::dvec3 c, glm::ivec3 d, At at) {
    c = glm::clamp(c, glm::dvec3(0.0), glm::dvec3(d - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(c)), d - 2);
    const glm::dvec3 f = c - glm::dvec3(i0);
    T sum{};
    for (int k = 0; k < 8; ++k) {
        const glm::ivec3 o(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        const double w =
            (o.x ? f.x : 1.0 - f.x) * (o.y ? f.y : 1.0 - f.y) * (o.z ? f.z : 1.0 - f.z);
        sum += static_cast<float>(w) * at(i0 + o);
    }
    return sum;
}

// The half float's precision (11 significant bits) for a component as large as the largest
// one possible (2^15 units of the scale), with room for the rounding of the differences.
float tolerance(const Built& field) { return field.scale * 32768.0f * 1.0e-3f; }

TEST(GradientTexture, LinearFieldIsExactInsideForAStepOfOneTexel) {
    const glm::ivec3 d(9, 7, 6);
    const glm::dvec3 spacing(0.5, 2.0, 1.25);  // native brick: a texel is a voxel
    const glm::dvec3 slope(3.0, 0.7, -1.5);    // data units per world unit
    const ResampledBrick b = makeBrick(d, [&](glm::ivec3 p) {
        return static_cast<float>(glm::dot(slope, glm::dvec3(p) * spacing));
    });
    const Built field = build(b, spacing);
    const std::vector<glm::vec4>& t = field.texels;
    ASSERT_EQ(t.size(), static_cast<std::size_t>(d.x) * d.y * d.z);
    for (int z = 1; z < d.z - 1; ++z)
        for (int y = 1; y < d.y - 1; ++y)
            for (int x = 1; x < d.x - 1; ++x) {
                const glm::vec4 g = t[indexOf({x, y, z}, d)];
                for (int a = 0; a < 3; ++a)
                    EXPECT_NEAR(g[a], slope[a], tolerance(field)) << x << "," << y << "," << z;
                EXPECT_EQ(g.w, 1.0f);
            }
    // At the faces the outer neighbour clamps to the face texel: half the difference.
    const glm::vec4 corner = t[indexOf({0, 0, 0}, d)];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(corner[a], 0.5 * slope[a], tolerance(field));
    const glm::vec4 far = t[indexOf(d - 1, d)];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(far[a], 0.5 * slope[a], tolerance(field));
}

TEST(GradientTexture, ReachesOneVoxelEitherWayOnAnUpsampledBrick) {
    // 2.5 texels a voxel along x and y: the difference reaches 2.5 texels either way.
    const glm::ivec3 d(16, 12, 3);
    const glm::dvec3 perVoxel(2.5, 2.5, 1.0), spacing(1.0, 0.8, 2.0);
    const glm::dvec3 texelWorld = spacing / perVoxel;
    const glm::dvec3 slope(-0.4, 2.0, 0.25);
    const ResampledBrick b = makeBrick(
        d,
        [&](glm::ivec3 p) {
            return static_cast<float>(glm::dot(slope, glm::dvec3(p) * texelWorld));
        },
        perVoxel);
    const Built field = build(b, spacing);
    for (int y = 3; y < d.y - 3; ++y)
        for (int x = 3; x < d.x - 3; ++x) {
            const glm::vec4 g = field.texels[indexOf({x, y, 1}, d)];
            for (int a = 0; a < 3; ++a)
                EXPECT_NEAR(g[a], slope[a], tolerance(field)) << x << "," << y;
        }
    // A linear field cannot tell the reach; x³ can: with the ends linear between texels, the
    // difference over ±h texels is (L(x + h) − L(x − h))/(2h·texel), L the texels' linear
    // interpolant; a reach of one texel would give (3x² + 1)/texel.
    const double h = 3.5;
    const ResampledBrick cube = makeBrick(
        d, [&](glm::ivec3 p) { return static_cast<float>(p.x * p.x * p.x); },
        glm::dvec3(h, 1.0, 1.0));
    const Built cf = build(cube, glm::dvec3(1.0));
    const auto lerpCube = [](double s) {
        const double i = std::floor(s), f = s - i;
        return (1.0 - f) * i * i * i + f * (i + 1.0) * (i + 1.0) * (i + 1.0);
    };
    const double texel = 1.0 / h;
    for (int x = 4; x < d.x - 4; ++x) {
        const double want = (lerpCube(x + h) - lerpCube(x - h)) / (2.0 * h * texel);
        EXPECT_NEAR(cf.texels[indexOf({x, 5, 1}, d)].x, want, tolerance(cf)) << x;
        EXPECT_GT(std::abs(want - (3.0 * x * x + 1.0) / texel), 5.0 * tolerance(cf));
    }
}

TEST(GradientTexture, FilteredTexelsAreTheCentralDifferenceOfTheFilteredBrick) {
    const glm::ivec3 d(11, 10, 9);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const ResampledBrick b = makeBrick(d, [&](glm::ivec3) { return u(rng); });
    const glm::dvec3 spacing(1.0, 0.5, 2.0);
    const Built field = build(b, spacing);
    const auto value = [&](glm::ivec3 p) {
        p = glm::clamp(p, glm::ivec3(0), d - 1);
        return b.values[indexOf(p, d)];
    };
    const auto stored = [&](glm::ivec3 p) { return glm::vec3(field.texels[indexOf(p, d)]); };
    std::uniform_real_distribution<double> pos(0.0, 1.0);
    for (int n = 0; n < 500; ++n) {
        // Anywhere a ±1 texel step stays inside the texture: no clamping on either side.
        const glm::dvec3 c(1.0 + pos(rng) * (d.x - 3), 1.0 + pos(rng) * (d.y - 3),
                           1.0 + pos(rng) * (d.z - 3));
        const glm::vec3 filtered = trilinear<glm::vec3>(c, d, stored);
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 e(0.0);
            e[a] = 1.0;
            const float diff =
                trilinear<float>(c + e, d, value) - trilinear<float>(c - e, d, value);
            EXPECT_NEAR(filtered[a], diff / (2.0 * spacing[a]), tolerance(field))
                << "axis " << a << " at " << c.x << "," << c.y << "," << c.z;
        }
    }
}

TEST(GradientTexture, ANanTexelClearsWhereTheDifferencesReachIt) {
    const glm::ivec3 d(7, 7, 7), hole(3, 4, 2);
    const ResampledBrick b = makeBrick(d, [&](glm::ivec3 p) {
        return p == hole ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(p.x + p.y);
    });
    const Built field = build(b, glm::dvec3(1.0));
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const glm::ivec3 p(x, y, z), off = glm::abs(p - hole);
                const bool reaches = off.x + off.y + off.z == 1;  // one of its 6 neighbours
                const glm::vec4 g = field.texels[indexOf(p, d)];
                EXPECT_EQ(g.w, reaches ? 0.0f : 1.0f) << x << "," << y << "," << z;
                if (reaches) {
                    EXPECT_EQ(glm::vec3(g), glm::vec3(0.0f));
                } else if (p != hole && x > 0 && x < d.x - 1) {  // faces clamp
                    EXPECT_NEAR(g.x, 1.0f, tolerance(field));
                }
            }
}

TEST(GradientTexture, ScaleIsAPowerOfTwoThatBoundsEveryComponent) {
    const glm::ivec3 d(8, 8, 8);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-300.0f, 500.0f);
    const ResampledBrick b = makeBrick(d, [&](glm::ivec3) { return u(rng); });
    const glm::dvec3 spacing(0.1, 0.25, 1.0);
    const Built field = build(b, spacing);
    int exponent = 0;
    EXPECT_EQ(std::frexp(field.scale, &exponent), 0.5f);
    // The bound is (max − min)/(2·0.1) ≈ 4000 → 4096 = 2^15 · 2^-3: not wastefully large.
    EXPECT_EQ(field.scale, 0.125f);
    float largest = 0.0f;
    for (const glm::vec4& t : field.texels)
        for (int a = 0; a < 3; ++a) largest = std::max(largest, std::abs(t[a]) / field.scale);
    EXPECT_LE(largest, 32768.0f);
    EXPECT_GT(largest, 8192.0f);
    // A constant brick still has a usable scale, and no gradient.
    const ResampledBrick flat = makeBrick(d, [](glm::ivec3) { return 2.0f; });
    const Built still = build(flat, spacing);
    EXPECT_EQ(still.scale, 1.0f);
    for (const glm::vec4& t : still.texels) EXPECT_EQ(t, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
}

TEST(GradientTexture, SmallGradientsKeepTheirDirection) {
    // A large gradient at one face and one a million times smaller inside: the small one's
    // direction survives storage to the half float's precision.
    const glm::ivec3 d(9, 9, 9);
    const ResampledBrick b = makeBrick(d, [](glm::ivec3 p) {
        if (p.x == 0) return 1000.0f;
        return static_cast<float>(1e-3 * (p.y + 2.0 * p.z));
    });
    const Built field = build(b, glm::dvec3(1.0));
    const glm::vec3 g = glm::vec3(field.texels[indexOf({4, 4, 4}, d)]);
    EXPECT_NEAR(g.x, 0.0f, 1e-9f);
    EXPECT_NEAR(g.y, 1e-3f, 1e-3f * 1e-3f);
    EXPECT_NEAR(g.z, 2e-3f, 2e-3f * 1e-3f);
}

}  // namespace
}  // namespace kdswap::node
