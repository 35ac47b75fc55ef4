// The GL brick renderer against the CPU reference (same rays, same planes, the exact
// trilinear interpolant of the same grid as the field), k-d splits composited on the CPU
// against the one-brick render (seams must be invisible), the empty-brick skip, and the
// depth channel against an analytic sphere.
#include "node/volume_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "src/kd_tree.h"
#include "src/log.h"
#include "src/reference_render.h"

namespace kdswap::node {
namespace {

// A scalar grid in VTK image-data convention: voxel (i,j,k) at origin + (i,j,k)·spacing.
struct Grid {
    glm::ivec3 dims{0};
    glm::dvec3 origin{0.0};
    glm::dvec3 spacing{1.0};
    std::vector<float> values;

    float at(int i, int j, int k) const {
        return values[(static_cast<std::size_t>(k) * dims.y + j) * dims.x + i];
    }
    VolumeInfo info() const {
        VolumeInfo v;
        v.path = "test-grid";
        v.format = "generator";
        v.dims = dims;
        v.spacing = spacing;
        v.origin = origin;
        return v;
    }
    // The exact trilinear interpolant (what a clamp-to-edge GL_LINEAR texture computes),
    // in double; NaN neighbours propagate.
    double trilinear(const glm::dvec3& p) const {
        glm::dvec3 q = (p - origin) / spacing;
        int i0[3];
        double f[3];
        for (int a = 0; a < 3; ++a) {
            q[a] = std::clamp(q[a], 0.0, static_cast<double>(dims[a] - 1));
            i0[a] = std::min(static_cast<int>(std::floor(q[a])), std::max(dims[a] - 2, 0));
            f[a] = q[a] - i0[a];
        }
        double sum = 0.0;
        for (int c = 0; c < 8; ++c) {
            double w = 1.0;
            int idx[3];
            for (int a = 0; a < 3; ++a) {
                const int bit = (c >> a) & 1;
                w *= bit ? f[a] : 1.0 - f[a];
                idx[a] = std::min(i0[a] + bit, dims[a] - 1);
            }
            sum += w * at(idx[0], idx[1], idx[2]);
        }
        return sum;
    }
};

template <typename F>
Grid sampleGrid(glm::ivec3 dims, glm::dvec3 origin, glm::dvec3 spacing, F field) {
    Grid g{dims, origin, spacing, {}};
    g.values.resize(static_cast<std::size_t>(dims.x) * dims.y * dims.z);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                g.values[(static_cast<std::size_t>(k) * dims.y + j) * dims.x + i] =
                    static_cast<float>(field(origin + glm::dvec3(i, j, k) * spacing));
    return g;
}

// A native-resolution brick: the ghosted voxels as they are.
ResampledBrick nativeBrick(const Grid& g, const Brick& b) {
    ResampledBrick r;
    r.dims = b.ghosted.extent();
    r.indexDomain = {glm::dvec3(b.ghosted.lo), glm::dvec3(b.ghosted.hi - 1)};
    r.ownedIndexRegion = b.ownedIndexRegion;
    r.minValue = std::numeric_limits<float>::infinity();
    r.maxValue = -std::numeric_limits<float>::infinity();
    for (int k = b.ghosted.lo.z; k < b.ghosted.hi.z; ++k)
        for (int j = b.ghosted.lo.y; j < b.ghosted.hi.y; ++j)
            for (int i = b.ghosted.lo.x; i < b.ghosted.hi.x; ++i) {
                const float v = g.at(i, j, k);
                r.values.push_back(v);
                if (!std::isfinite(v)) continue;
                r.minValue = std::min(r.minValue, v);
                r.maxValue = std::max(r.maxValue, v);
            }
    if (r.minValue > r.maxValue) r.minValue = r.maxValue = 0.0f;
    return r;
}

ResampledBrick wholeGrid(const Grid& g) { return nativeBrick(g, KdTree(g.dims, 1).brick(0, 0)); }

// Colour varies with the value; opacity ramps from 0 at `alphaStart` to `alphaMax` at 1.
TransferFunction rampTf(double alphaStart, float alphaMax) {
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i) {
        const double x = static_cast<double>(i) / (TransferFunction::kTableSize - 1);
        const double a = std::max(0.0, (x - alphaStart) / (1.0 - alphaStart)) * alphaMax;
        table[i] =
            glm::vec4(static_cast<float>(x), static_cast<float>(1.0 - x),
                      static_cast<float>(0.5 + 0.5 * std::sin(9.0 * x)), static_cast<float>(a));
    }
    return TransferFunction(0.0, 1.0, table);
}

// A smooth anisotropic blob, below the TF's opacity threshold at the grid's faces so that
// float-versus-double decisions at the volume boundary cannot matter.
Grid blobGrid() {
    const glm::ivec3 dims(33, 29, 31);
    const glm::dvec3 origin(-3.0, 2.0, 5.0), spacing(0.9, 1.1, 1.3);
    const glm::dvec3 centre = origin + 0.5 * glm::dvec3(dims - 1) * spacing;
    const glm::dvec3 sigma = 0.3 * glm::dvec3(dims - 1) * spacing;
    return sampleGrid(dims, origin, spacing, [&](const glm::dvec3& p) {
        const glm::dvec3 d = (p - centre) / sigma;
        return std::exp(-glm::dot(d, d)) * (1.0 + 0.15 * std::sin(0.7 * p.x + 0.4 * p.y));
    });
}

RenderParams viewOf(const Grid& g, bool orthographic, int width = 96, int height = 80) {
    RenderParams p;
    p.width = width;
    p.height = height;
    const Box3d box = g.info().worldBox();
    Camera c = resetCamera(box, Camera{}, {});
    // An oblique view so that slices cut every axis.
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.45, 0.55, 0.7));
    c.position = c.focalPoint + dir * glm::length(c.position - c.focalPoint);
    c.viewUp = {0.1, 1.0, 0.0};
    c.parallelProjection = orthographic;
    p.camera = c;
    p.sampleDistance = 0.5;
    p.opacityUnitDistance = 1.5;
    return p;
}

// Front-to-back composite of per-brick images in visibility order (the serial reference of
// what the compositor does).
Image compositeBricks(VolumeRenderer& renderer, const Grid& g, int bricks,
                      const RenderParams& params, const TransferFunction& tf) {
    const KdTree tree(g.dims, bricks);
    const CameraFrame frame =
        cameraFrame(params.camera, static_cast<double>(params.width) / params.height);
    Image sum(params.width, params.height);
    for (int leaf : tree.visibilityOrder(frame, g.origin, g.spacing)) {
        renderer.setBrick(nativeBrick(g, tree.brick(leaf, 1)), g.info());
        const BrickImage b = renderer.render(params, tf);
        for (int y = 0; y < params.height; ++y)
            for (int x = 0; x < params.width; ++x) {
                const glm::vec4 v = b.image.at(x, y);
                const bool inside =
                    x >= b.rect.x0 && x < b.rect.x1 && y >= b.rect.y0 && y < b.rect.y1;
                if (!inside) {
                    EXPECT_EQ(v, glm::vec4(0.0f)) << "outside rect at " << x << "," << y;
                }
                sum.at(x, y) = over(sum.at(x, y), v);
            }
    }
    return sum;
}

double maxAlpha(const Image& im) {
    double m = 0.0;
    for (int i = 0; i < im.width() * im.height(); ++i) m = std::max(m, double(im.rgba()[i].a));
    return m;
}

// Failure report: where the images differ most (writeImage lands with the image writers).
void reportWorstPixel(const Image& a, const Image& b) {
    double worst = -1.0;
    int wx = 0, wy = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec4 d = glm::abs(a.at(x, y) - b.at(x, y));
            const double m = std::max({d.r, d.g, d.b, d.a});
            if (m > worst) worst = m, wx = x, wy = y;
        }
    const glm::vec4 p = a.at(wx, wy), q = b.at(wx, wy);
    ADD_FAILURE() << "worst pixel (" << wx << "," << wy << "): (" << p.r << " " << p.g << " " << p.b
                  << " " << p.a << ") vs (" << q.r << " " << q.g << " " << q.b << " " << q.a << ")";
}

VolumeRenderer& sharedRenderer() {
    static VolumeRenderer renderer;
    return renderer;
}

TEST(VolumeRenderer, DescribesAGl45Context) {
    const std::string d = sharedRenderer().glDescription();
    std::cout << d << "\n";
    EXPECT_NE(d.find("4.5"), std::string::npos) << d;
}

// Tolerance: the two renderers take the same samples; they differ only by float rounding of
// the sample point (|q|·2⁻²⁴ ≈ 1e-5 voxel, times a value gradient < 0.1 per voxel), of the
// filter weights (llvmpipe filters float textures with float weights), the TF lookup and
// pow, and of the back-to-front float blend of ~100 samples, each ~1e-7 relative; measured
// 2e-6 on llvmpipe (Mesa 22.3). 2e-5 leaves an order of magnitude; a missing or shifted
// plane would cost ~α' ≈ 0.1 somewhere.
TEST(VolumeRenderer, MatchesTheCpuReference) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (bool ortho : {true, false}) {
        const RenderParams params = viewOf(g, ortho);
        const Image gl = renderer.render(params, tf).image;
        const Image ref = renderReference(
            referenceParams(params), tf, [&](const glm::dvec3& p) { return g.trilinear(p); },
            g.info().worldBox());
        EXPECT_GT(maxAlpha(ref), 0.5) << "the view must see the blob";
        const double err = maxAbsDifference(gl, ref);
        std::cout << (ortho ? "orthographic" : "perspective") << ": max |GL − ref| = " << err
                  << ", PSNR " << psnr(gl, ref) << " dB\n";
        EXPECT_LT(err, 2e-5) << (ortho ? "orthographic" : "perspective");
        if (err >= 2e-5) reportWorstPixel(gl, ref);
    }
}

// Empty-space skipping: with a transfer function that shows only the blob's core, the brick
// draws a much smaller region and screen rectangle, and the image is still the reference's.
TEST(VolumeRenderer, SkipsEmptySpaceExactly) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const RenderParams params = viewOf(g, false);
    const Rect everywhere = renderer.render(params, rampTf(0.0, 0.6f)).rect;
    const TransferFunction core = rampTf(0.8, 0.9f);
    const BrickImage b = renderer.render(params, core);
    EXPECT_LT(b.rect.area() * 2, everywhere.area()) << "the visible core should need less";
    const Image ref = renderReference(
        referenceParams(params), core, [&](const glm::dvec3& p) { return g.trilinear(p); },
        g.info().worldBox());
    EXPECT_GT(maxAlpha(ref), 0.2) << "the view must see the core";
    const double err = maxAbsDifference(b.image, ref);
    EXPECT_LT(err, 2e-5);
    if (err >= 2e-5) reportWorstPixel(b.image, ref);
}

// A perspective eye inside the volume: the brick covers the whole frame, planes start just in
// front of the eye and their polygons are clipped to the frame on the CPU.
TEST(VolumeRenderer, MatchesTheReferenceWithTheEyeInsideTheVolume) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    RenderParams params = viewOf(g, false);
    const glm::dvec3 centre = g.info().worldBox().center();
    params.camera.position = centre + glm::dvec3(3.1, -2.3, 9.7);
    params.camera.focalPoint = centre + glm::dvec3(0.4, 0.2, -1.0);
    params.camera.viewAngle = 70.0;
    const Image ref = renderReference(
        referenceParams(params), tf, [&](const glm::dvec3& p) { return g.trilinear(p); },
        g.info().worldBox());
    renderer.setBrick(wholeGrid(g), g.info());
    const BrickImage one = renderer.render(params, tf);
    EXPECT_EQ(one.rect, one.image.bounds());
    const double err = maxAbsDifference(one.image, ref);
    std::cout << "eye inside: max |GL − ref| = " << err << "\n";
    EXPECT_LT(err, 2e-5);
    if (err >= 2e-5) reportWorstPixel(one.image, ref);
    const Image many = compositeBricks(renderer, g, 4, params, tf);
    EXPECT_LT(maxAbsDifference(one.image, many), 2e-5);
}

// NaN voxels are transparent: wherever the trilinear stencil touches one, the sample is
// skipped, in the reference as in the shader.
TEST(VolumeRenderer, SkipsNonFiniteSamplesLikeTheReference) {
    Grid g = blobGrid();
    for (int n = 0; n < 40; ++n) {
        const std::size_t i = (static_cast<std::size_t>(n) * 7919 + 12345) % g.values.size();
        g.values[i] = n % 3 == 0 ? std::numeric_limits<float>::infinity()
                                 : std::numeric_limits<float>::quiet_NaN();
    }
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    const RenderParams params = viewOf(g, false);
    renderer.setBrick(wholeGrid(blobGrid()), g.info());
    const Image clean = renderer.render(params, tf).image;
    renderer.setBrick(wholeGrid(g), g.info());
    const Image gl = renderer.render(params, tf).image;
    EXPECT_GT(maxAbsDifference(gl, clean), 0.01) << "the non-finite voxels must show";
    const Image ref = renderReference(
        referenceParams(params), tf, [&](const glm::dvec3& p) { return g.trilinear(p); },
        g.info().worldBox());
    for (int i = 0; i < gl.width() * gl.height(); ++i)
        ASSERT_TRUE(std::isfinite(gl.rgba()[i].r) && std::isfinite(gl.rgba()[i].a));
    const double err = maxAbsDifference(gl, ref);
    std::cout << "with NaN/Inf voxels: max |GL − ref| = " << err << "\n";
    EXPECT_LT(err, 2e-5);
    if (err >= 2e-5) reportWorstPixel(gl, ref);
}

// Every sample is drawn by exactly one brick: the composite of 2..5 bricks equals the
// one-brick render up to float reassociation of the blend (~1e-6); a missing plane at a seam
// shows as ~1e-2 (measured by removing the quarter-voxel polygon growth).
TEST(VolumeRenderer, KdBricksCompositeToTheOneBrickRender) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    for (bool ortho : {true, false}) {
        const RenderParams params = viewOf(g, ortho);
        renderer.setBrick(wholeGrid(g), g.info());
        const Image one = renderer.render(params, tf).image;
        for (int n = 2; n <= 5; ++n) {
            const Image many = compositeBricks(renderer, g, n, params, tf);
            const double err = maxAbsDifference(one, many);
            std::cout << (ortho ? "orthographic" : "perspective") << " " << n
                      << " bricks: max |1 − n| = " << err << "\n";
            EXPECT_LT(err, 2e-5) << n << " bricks, " << (ortho ? "orthographic" : "perspective");
            if (err >= 2e-5) reportWorstPixel(one, many);
        }
    }
}

// Planes through the shared faces and the volume's faces: an orthographic view down −x with
// dyadic numbers puts samples exactly on the k-d seams (index 16.5, …) and on the volume's
// faces (index 0 and 32). Half-open ownership must draw a seam sample once, and the closed
// upper volume face must be drawn as the reference (closed box) does. The field is a ramp
// that is visible everywhere, faces included. (Measured: closing every upper face doubles the
// seam samples, 3e-3; opening the volume's upper face loses a plane, 1.4e-2.)
TEST(VolumeRenderer, SamplesOnSeamsAndFacesAreDrawnOnce) {
    const glm::ivec3 dims(33, 29, 31);
    const Grid g = sampleGrid(dims, {-4.0, 2.0, 5.0}, {0.5, 1.1, 1.3}, [&](const glm::dvec3& p) {
        return 0.3 + 0.2 * (p.x + 4.0) / 16.0 + 0.2 * (p.y - 2.0) / 30.8 +
               0.1 * std::sin(0.3 * p.z);
    });
    const TransferFunction tf = rampTf(0.0, 0.6f);
    RenderParams params;
    params.width = 48;
    params.height = 40;
    params.camera.parallelProjection = true;
    params.camera.focalPoint = g.info().worldBox().center();  // x = 4 exactly
    params.camera.position = params.camera.focalPoint + glm::dvec3(64.0, 0.0, 0.0);
    params.camera.viewUp = {0.0, 1.0, 0.0};
    params.camera.parallelScale = 25.0;
    params.sampleDistance = 0.25;  // planes at every half voxel along x: t = 56 … 72
    params.opacityUnitDistance = 1.5;
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const Image one = renderer.render(params, tf).image;
    const Image ref = renderReference(
        referenceParams(params), tf, [&](const glm::dvec3& p) { return g.trilinear(p); },
        g.info().worldBox());
    const double errRef = maxAbsDifference(one, ref);
    std::cout << "axis-aligned: max |GL − ref| = " << errRef << "\n";
    EXPECT_LT(errRef, 2e-5);
    if (errRef >= 2e-5) reportWorstPixel(one, ref);
    for (int n = 2; n <= 5; ++n) {
        const Image many = compositeBricks(renderer, g, n, params, tf);
        const double err = maxAbsDifference(one, many);
        std::cout << "axis-aligned " << n << " bricks: max |1 − n| = " << err << "\n";
        EXPECT_LT(err, 2e-5) << n << " bricks";
        if (err >= 2e-5) reportWorstPixel(one, many);
    }
}

TEST(VolumeRenderer, SkipsBricksTheTransferFunctionHides) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const RenderParams params = viewOf(g, false);
    // All-zero opacity.
    std::vector<glm::vec4> clear(TransferFunction::kTableSize, glm::vec4(1.0f, 0.5f, 0.2f, 0.0f));
    BrickImage b = renderer.render(params, TransferFunction(0.0, 1.0, clear));
    EXPECT_TRUE(b.rect.empty());
    EXPECT_EQ(maxAbsDifference(b.image, Image(params.width, params.height)), 0.0);
    // Opaque only above every value the brick holds (the blob peaks near 1.15).
    std::vector<glm::vec4> high = clear;
    for (int i = 0; i < TransferFunction::kTableSize; ++i)
        if (i > TransferFunction::kTableSize / 2) high[i].a = 1.0f;
    b = renderer.render(params, TransferFunction(0.0, 3.0, high));
    EXPECT_TRUE(b.rect.empty());
    // Sanity: the same brick under a visible TF draws something.
    b = renderer.render(params, rampTf(0.25, 0.6f));
    EXPECT_FALSE(b.rect.empty());
    EXPECT_GT(maxAlpha(b.image), 0.1);
}

// A sphere's signed distance with a step TF: the depth channel is the first plane at or
// behind the analytic hit, t_hit ≤ depth < t_hit + Δs, up to the trilinear interpolation
// of the distance field (≤ h²/(8R) ≈ 0.02) and the TF step's width (2/1023 in value).
TEST(VolumeRenderer, DepthIsTheFirstOpaquePlane) {
    const glm::ivec3 dims(30, 27, 33);
    const glm::dvec3 origin(1.0, -2.0, 0.5), spacing(1.0, 1.2, 0.9);
    const glm::dvec3 centre = origin + 0.5 * glm::dvec3(dims - 1) * spacing;
    const double radius = 9.0;
    const Grid g = sampleGrid(dims, origin, spacing, [&](const glm::dvec3& p) {
        return (radius - glm::length(p - centre)) / radius;
    });
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i)
        table[i] = glm::vec4(1.0f, 1.0f, 1.0f, i >= TransferFunction::kTableSize / 2 ? 1.0f : 0.0f);
    const TransferFunction tf(-1.0, 1.0, table);  // entry 511.5 ↔ value 0
    VolumeRenderer& renderer = sharedRenderer();
    for (bool ortho : {true, false}) {
        RenderParams params = viewOf(g, ortho, 64, 56);
        params.withDepth = true;
        params.depthThreshold = 0.5f;
        params.sampleDistance = 0.4;
        const KdTree tree(dims, 3);  // depth across bricks: the nearest wins
        const CameraFrame frame = cameraFrame(params.camera, 64.0 / 56.0);
        Image depth(params.width, params.height, true);
        for (int leaf = 0; leaf < 3; ++leaf) {
            renderer.setBrick(nativeBrick(g, tree.brick(leaf, 1)), g.info());
            const BrickImage b = renderer.render(params, tf);
            ASSERT_TRUE(b.image.hasDepth());
            for (int i = 0; i < params.width * params.height; ++i)
                depth.depth()[i] = std::min(depth.depth()[i], b.image.depth()[i]);
        }
        int hits = 0;
        for (int py = 0; py < params.height; ++py)
            for (int px = 0; px < params.width; ++px) {
                const glm::dvec2 ndc = pixelNdc(px, py, params.width, params.height);
                // |a + t·b − c|² = R²: the first root is the analytic hit.
                const glm::dvec3 a = frame.pointAt(ndc, 0.0);
                const glm::dvec3 d = frame.pointAt(ndc, 1.0) - a;
                const glm::dvec3 m = a - centre;
                const double qa = glm::dot(d, d), qb = 2.0 * glm::dot(m, d);
                const double closest2 = glm::dot(m, m) - qb * qb / (4.0 * qa);
                const float got = depth.depthAt(px, py);
                if (closest2 > 1.2 * 1.2 * radius * radius) {
                    EXPECT_EQ(got, kNoDepth) << px << "," << py;
                } else if (closest2 < 0.8 * 0.8 * radius * radius) {
                    const double disc = qb * qb - 4.0 * qa * (glm::dot(m, m) - radius * radius);
                    const double tHit = (-qb - std::sqrt(disc)) / (2.0 * qa);
                    EXPECT_GE(got, tHit - 0.1) << px << "," << py;
                    EXPECT_LT(got, tHit + params.sampleDistance + 0.1) << px << "," << py;
                    ++hits;
                }
            }
        EXPECT_GT(hits, 100);
    }
}

TEST(VolumeRenderer, RejectsFramesBeyondTheGlLimits) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    RenderParams params = viewOf(g, false);
    params.width = 70000;
    EXPECT_THROW(renderer.render(params, rampTf(0.25, 0.6f)), Error);
}

}  // namespace
}  // namespace kdswap::node
