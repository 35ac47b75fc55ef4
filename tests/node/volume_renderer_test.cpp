// The GL brick renderer, both methods, against the CPU reference (same rays, same planes, the
// exact trilinear interpolant of the same grid as the field), for every classification and
// style; k-d splits composited on the CPU against the one-brick render (seams must be
// invisible, normals included); the effect each style must have (silhouettes on edges only,
// depth cueing monotone, MIP the analytic maximum, an isosurface at the analytic radius, a
// clip plane removing exactly its half-space); empty-space skipping and early termination
// against the full march.
#include "node/volume_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "src/kd_tree.h"
#include "src/log.h"
#include "src/projection.h"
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
            if (w == 0.0) continue;
            sum += w * at(idx[0], idx[1], idx[2]);
        }
        return sum;
    }
    ScalarField field() const {
        return [this](const glm::dvec3& p) { return trilinear(p); };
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

// A native-resolution brick: the voxels of its texture domain as they are (what
// resampleBrick does with --brick-res native).
ResampledBrick nativeBrick(const Grid& g, const Brick& b) {
    const Box3d domain = textureIndexDomain(b, g.dims);
    const glm::ivec3 lo(glm::floor(domain.lo)), hi(glm::ceil(domain.hi));
    ResampledBrick r;
    r.dims = hi - lo + 1;
    r.indexDomain = {glm::dvec3(lo), glm::dvec3(hi)};
    r.ownedIndexRegion = b.ownedIndexRegion;
    r.minValue = std::numeric_limits<float>::infinity();
    r.maxValue = -std::numeric_limits<float>::infinity();
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {
                const float v = g.at(i, j, k);
                r.values.push_back(v);
                if (!std::isfinite(v)) continue;
                r.minValue = std::min(r.minValue, v);
                r.maxValue = std::max(r.maxValue, v);
            }
    if (r.minValue > r.maxValue) r.minValue = r.maxValue = 0.0f;
    return r;
}

ResampledBrick wholeGrid(const Grid& g) { return nativeBrick(g, KdTree(g.dims, 1).brick(0, 3)); }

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
    // An oblique view so that samples cut every axis.
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.45, 0.55, 0.7));
    c.position = c.focalPoint + dir * glm::length(c.position - c.focalPoint);
    c.viewUp = {0.1, 1.0, 0.0};
    c.parallelProjection = orthographic;
    p.camera = c;
    p.sampleDistance = 0.5;
    p.opacityUnitDistance = 1.5;
    p.classification = Classification::Post;
    p.earlyTermination = 1.0f;  // the reference's default: every sample
    p.layers[0].gradientEpsilon = 1e-4f;
    p.layers[0].style.silhouettes.gradient = 0.05f;
    return p;
}

VolumeRenderer& sharedRenderer() {
    static VolumeRenderer renderer;
    return renderer;
}

// The renderer's frame as a full image (zero outside the brick's rectangle) and the rectangle.
struct Rendered {
    Image image;
    Rect rect;
    RenderCounters counters;
};

Rendered render(VolumeRenderer& renderer, const RenderParams& params, const TransferFunction& tf,
                const GradientOpacity* go = nullptr, bool countSamples = false) {
    comp::Frame frame;
    frame.width = params.width, frame.height = params.height;
    const std::size_t n = static_cast<std::size_t>(params.width) * params.height;
    frame.color.assign(n * 16, 0);
    frame.depth.assign(params.withDepth ? n : 0, kNoDepth);
    Rendered out;
    renderer.render(params, tf, go, frame, &out.counters, countSamples);
    out.rect = frame.active;
    out.image = Image(params.width, params.height, params.withDepth);
    for (int y = out.rect.y0; y < out.rect.y1; ++y)
        for (int x = out.rect.x0; x < out.rect.x1; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * params.width + x;
            std::memcpy(&out.image.at(x, y), frame.color.data() + i * 16, 16);
            if (params.withDepth) out.image.depthAt(x, y) = frame.depth[i];
        }
    return out;
}

// What the host shows: projections classified.
Image shown(const Image& raw, const RenderParams& params, const TransferFunction& tf) {
    Image im = raw;
    classifyProjected(params.layers[0].style.projection, im.rgba(),
                      static_cast<std::size_t>(im.width()) * im.height(), tf);
    return im;
}

// The compositor's operator on two pixels, written out (front f, back b).
glm::vec4 combine(Projection p, const glm::vec4& f, const glm::vec4& b) {
    if (p == Projection::Composite) return over(f, b);
    if (p == Projection::Average) return f + b;
    if (!(f.a > 0.0f)) return b;
    if (!(b.a > 0.0f)) return f;
    return p == Projection::Mip ? glm::max(f, b) : glm::min(f, b);
}

// Front-to-back composite of per-brick images in visibility order (the serial reference of
// what the compositor does), raw (projections unclassified).
Image compositeBricks(VolumeRenderer& renderer, const Grid& g, int bricks,
                      const RenderParams& params, const TransferFunction& tf,
                      const GradientOpacity* go = nullptr) {
    const KdTree tree(g.dims, bricks);
    const CameraFrame frame =
        cameraFrame(params.camera, static_cast<double>(params.width) / params.height);
    Image sum(params.width, params.height, params.withDepth);
    for (int leaf : tree.visibilityOrder(frame, g.origin, g.spacing)) {
        renderer.setBrick(nativeBrick(g, tree.brick(leaf, 3)), g.info());
        const Rendered b = render(renderer, params, tf, go);
        for (int y = 0; y < params.height; ++y)
            for (int x = 0; x < params.width; ++x) {
                sum.at(x, y) =
                    combine(params.layers[0].style.projection, sum.at(x, y), b.image.at(x, y));
                if (params.withDepth)
                    sum.depthAt(x, y) = std::min(sum.depthAt(x, y), b.image.depthAt(x, y));
            }
    }
    return sum;
}

double maxAlpha(const Image& im) {
    double m = 0.0;
    for (int i = 0; i < im.width() * im.height(); ++i) m = std::max(m, double(im.rgba()[i].a));
    return m;
}

// Failure report: where the images differ most.
void reportWorstPixel(const Image& a, const Image& b, const std::string& what) {
    double worst = -1.0;
    int wx = 0, wy = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec4 d = glm::abs(a.at(x, y) - b.at(x, y));
            const double m = std::max({d.r, d.g, d.b, d.a});
            if (!(m <= worst)) worst = m, wx = x, wy = y;
        }
    const glm::vec4 p = a.at(wx, wy), q = b.at(wx, wy);
    ADD_FAILURE() << what << ": worst pixel (" << wx << "," << wy << "): (" << p.r << " " << p.g
                  << " " << p.b << " " << p.a << ") vs (" << q.r << " " << q.g << " " << q.b << " "
                  << q.a << ")";
}

void expectClose(const Image& a, const Image& b, double bound, const std::string& what) {
    const double err = maxAbsDifference(a, b);
    std::cout << what << ": max difference " << err << " (bound " << bound << "), PSNR "
              << psnr(a, b) << " dB\n";
    EXPECT_LE(err, bound) << what;
    if (!(err <= bound)) reportWorstPixel(a, b, what);
}

const char* methodOf(const RenderParams& p) { return methodName(p.method); }

TEST(VolumeRenderer, DescribesAGl45Context) {
    const std::string d = sharedRenderer().glDescription();
    std::cout << d << "\n";
    EXPECT_NE(d.find("4.5"), std::string::npos) << d;
}

// Tolerance: the renderers take the same samples; they differ only by float rounding of the
// sample point (|q|·2⁻²⁴ ≈ 1e-5 voxel, times a value gradient < 0.1 per voxel), of the filter
// weights (llvmpipe filters float textures with float weights), the TF lookup and pow, and of
// the float blend of ~100 samples, each ~1e-7 relative; measured 2e-6 on llvmpipe (Mesa 22.3).
// 2e-5 leaves an order of magnitude; a missing or shifted plane would cost ~α' ≈ 0.1.
constexpr double kPostBound = 2e-5;

TEST(VolumeRenderer, BothMethodsMatchTheCpuReference) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
        for (bool ortho : {true, false}) {
            RenderParams params = viewOf(g, ortho);
            params.method = m;
            const Image gl = render(renderer, params, tf).image;
            const Image ref = renderReference(referenceParams(params, g.spacing), tf, g.field(),
                                              g.info().worldBox());
            EXPECT_GT(maxAlpha(ref), 0.5) << "the view must see the blob";
            expectClose(gl, ref, kPostBound,
                        fmt(methodOf(params), ortho ? " orthographic" : " perspective"));
        }
}

// Pre-integration: the GL table (256² bins, bilinear, up to 48 sub-segments) against the
// reference's direct integration of every segment (256 sub-segments of the exact values).
// tests/src/preintegration_test.cpp holds a table lookup within 3e-4 of the exact segment for
// this transfer function (bilinear interpolation between bins, worst at the opacity ramp's
// kink); a ray meets at most ~33 segments of visible opacity here (the blob's visible part is
// ~40 world units across at a step of 1.2), so the image is within 33·3e-4 ≈ 1e-2. Shifting
// the table by half a bin (the classic texture-coordinate slip) moves every segment by ~5e-3,
// the image by ~0.1.
TEST(VolumeRenderer, PreIntegrationMatchesTheDirectIntegral) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
        for (bool ortho : {true, false}) {
            RenderParams params = viewOf(g, ortho);
            params.method = m;
            params.classification = Classification::Pre;
            params.sampleDistance = 1.2;  // coarse: segments span many table bins
            const Image gl = render(renderer, params, tf).image;
            const Image ref = renderReference(referenceParams(params, g.spacing), tf, g.field(),
                                              g.info().worldBox());
            expectClose(
                gl, ref, 1e-2,
                fmt(methodOf(params), " pre-integrated", ortho ? " orthographic" : " perspective"));
        }
}

// The styles, each against the reference, both methods. Bounds: as kPostBound, plus for the
// gradient styles the float central differences (two samples differing by ~0.1, each with
// ~1e-5 relative error: 1e-6 in g, |g| ~ 0.05 → 2e-5 relative in the normal) through pow(n·h,
// 24) in the highlight (×24): ~5e-4 of the specular term at worst; for the isosurfaces the
// secant's residual (6 Illinois steps: ~1e-6 of a step) and the float crossing of a trilinear
// cubic, a lit colour within ~1e-3; for caps the float cap point (|t|·2⁻²³ ≈ 1e-5 index units
// at t ≈ 100, through |∇f|·capGain into α: ~1e-5). Every style must also change the image by
// more than 0.02 somewhere (a style that silently did nothing would pass the comparison). A
// style applied wrongly (a normal flipped, a term missing, the wrong depth) changes pixels by
// 0.05 or more.
//
// Clipping: a sample within float rounding of a clip surface (|q|·2⁻²³ ≈ 2e-5 index units) may
// land on either side in float and in double; at a step of 0.5 about one sample in 10⁴
// crossings does, in a few pixels of an image, each by at most one sample's α' (≤ 0.26 for
// rampTf). Those pixels (at most 4) may exceed the bound, up to that. Likewise a ray that grazes
// an isosurface (the field along it peaks near the isovalue within one step) brackets three
// roots, and the GPU's secant and the reference's bisection may settle on different ones: a few
// pixels along the isosurface's silhouette, each off by at most that surface's α·ΔC ≤ 0.26.
// Two-sided lighting under a world light turns the normal towards the viewer, so a sample
// whose normal is within rounding of perpendicular to the view (the gradient texture's half
// floats: ~5e-4 in n) may be lit from either side in GL and in the reference: n·L changes
// sign, a pixel by up to one sample's α' (one such pixel in this image).
struct StyleCase {
    const char* name;
    std::function<void(RenderParams&)> apply;
    double bound;
    bool projection = false;  // classified by a TF that shows every value
    int flips = 0;            // pixels allowed a flipped sample or a grazed isosurface
};

void expectCloseWithFlips(const Image& a, const Image& b, double bound, int flips,
                          const std::string& what) {
    int over = 0;
    double worstOver = 0.0;
    for (int i = 0; i < a.width() * a.height(); ++i) {
        const glm::vec4 d = glm::abs(a.rgba()[i] - b.rgba()[i]);
        const double m = std::max({d.r, d.g, d.b, d.a});
        if (!(m <= bound)) ++over, worstOver = std::max(worstOver, m);
    }
    if (over == 0) {
        expectClose(a, b, bound, what);
        return;
    }
    std::cout << what << ": " << over << " pixels over " << bound << " (worst " << worstOver
              << "), " << flips << " allowed up to 0.26\n";
    EXPECT_LE(over, flips) << what;
    EXPECT_LE(worstOver, 0.26) << what;
    if (over > flips || !(worstOver <= 0.26)) reportWorstPixel(a, b, what);
}

std::vector<StyleCase> styleCases(const Grid& g) {
    const Box3d box = g.info().worldBox();
    const glm::dvec3 c = box.center();
    return {
        {"phong", [](RenderParams& p) { p.layers[0].style.shading = Shading::Phong; }, 1e-3},
        {"phong world light",
         [](RenderParams& p) {
             p.layers[0].style.shading = Shading::Phong;
             p.layers[0].style.lighting.headlight = false;
             p.layers[0].style.lighting.direction = glm::normalize(glm::vec3(-0.3f, 0.8f, 0.5f));
         },
         1e-3, false, 2},
        {"gooch", [](RenderParams& p) { p.layers[0].style.shading = Shading::Gooch; }, 1e-3},
        {"density", [](RenderParams& p) { p.layers[0].style.density = 2.5f; }, kPostBound},
        {"silhouettes",
         [](RenderParams& p) {
             p.layers[0].style.silhouettes.enabled = true;
             p.layers[0].style.silhouettes.colour = glm::vec3(0.1f, 0.0f, 0.2f);
         },
         1e-3},
        {"gradient opacity", [](RenderParams& p) { p.layers[0].style.gradientOpacity = true; },
         1e-4},
        {"depth cue",
         [](RenderParams& p) {
             p.layers[0].style.depthCue.enabled = true;
             const double d = glm::length(p.camera.focalPoint - p.camera.position);
             p.layers[0].style.depthCue.near = static_cast<float>(d - 15.0);
             p.layers[0].style.depthCue.far = static_cast<float>(d + 15.0);
         },
         kPostBound},
        {"isosurfaces",
         [](RenderParams& p) {
             p.layers[0].style.shading = Shading::Phong;
             p.layers[0].style.isoCount = 2;
             p.layers[0].style.iso[0] = {0.85f, glm::vec4(1.0f, 0.8f, 0.2f, 0.5f)};
             p.layers[0].style.iso[1] = {0.55f, glm::vec4(0.2f, 0.6f, 1.0f, 0.35f)};
         },
         3e-3, false, 3},
        {"clip plane + caps",
         [c](RenderParams& p) {
             p.clip.planeCount = 1;
             p.clip.planes[0] = {c + glm::dvec3(0.5, 0.0, 0.0),
                                 glm::normalize(glm::dvec3(-1.0, 0.3, 0.2))};
             p.clip.capping = true;
             p.clip.capGain = 1.5f;
         },
         1e-4, false, 4},
        {"clip box + phong caps",
         [c](RenderParams& p) {
             p.layers[0].style.shading = Shading::Phong;
             p.clip.box = true;
             p.clip.boxWorld = {c - glm::dvec3(20.0, 3.0, 20.0), c + glm::dvec3(4.0, 20.0, 20.0)};
             p.clip.capping = true;
             p.clip.capGain = 1.5f;
         },
         1e-3, false, 4},
        {"mip", [](RenderParams& p) { p.layers[0].style.projection = Projection::Mip; }, kPostBound,
         true},
        {"minip", [](RenderParams& p) { p.layers[0].style.projection = Projection::Minip; },
         kPostBound, true},
        {"average", [](RenderParams& p) { p.layers[0].style.projection = Projection::Average; },
         kPostBound, true},
    };
}

GradientOpacity gradientRamp() {
    return makeGradientOpacity({{0.0, 0.1, 0.5, 0.0}, {0.06, 1.0, 0.5, 0.0}});
}

// A transfer function that shows every value (for the projections): opacity 0.2 to 1.
TransferFunction visibleTf() {
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i) {
        const float x = static_cast<float>(i) / (TransferFunction::kTableSize - 1);
        table[i] = glm::vec4(x, 0.5f + 0.5f * std::sin(6.0f * x), 1.0f - x, 0.2f + 0.8f * x);
    }
    return TransferFunction(-0.1, 1.2, table);
}

TEST(VolumeRenderer, EveryStyleMatchesTheCpuReference) {
    const Grid g = blobGrid();
    const GradientOpacity go = gradientRamp();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (const StyleCase& s : styleCases(g))
        for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
            for (bool ortho : {false, true}) {
                const TransferFunction tf = s.projection ? visibleTf() : rampTf(0.25, 0.6f);
                RenderParams plain = viewOf(g, ortho);
                plain.method = m;
                RenderParams params = plain;
                s.apply(params);
                const Image gl = shown(render(renderer, params, tf, &go).image, params, tf);
                const Image ref = renderReference(referenceParams(params, g.spacing), tf, g.field(),
                                                  g.info().worldBox(), &go);
                const std::string what =
                    fmt(s.name, ", ", methodOf(params), ortho ? ", orthographic" : ", perspective");
                EXPECT_GT(maxAlpha(ref), 0.2) << what;
                const Image without = render(renderer, plain, tf).image;
                EXPECT_GT(maxAbsDifference(gl, without), 0.02) << what << ": no effect";
                expectCloseWithFlips(gl, ref, s.bound, s.flips, what);
            }
}

// Pre-integrated styles: the segment's colour shaded by Simpson's rule over the gradients at
// its front, middle and back (each weighted by its gradient opacity), in GL and in the
// reference. Bound: the pre-integration table's 1e-2 (PreIntegrationMatchesTheDirectIntegral)
// with the styles' own error on top (1e-3), and PSNR ≥ 80 dB: the table's error is smooth
// over the image (measured 85–91 dB), a wrong rule is not. Shading each segment at its front
// alone moves pixels by 0.05–0.07 (48–51 dB); the trapezoid-like weights 1, 2, 1 stay within
// the max bound but fall to 67–78 dB.
TEST(VolumeRenderer, PreIntegratedStylesMatchTheCpuReference) {
    const Grid g = blobGrid();
    const GradientOpacity go = gradientRamp();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const TransferFunction tf = rampTf(0.25, 0.6f);
    const std::vector<StyleCase> cases = {
        {"phong", [](RenderParams& p) { p.layers[0].style.shading = Shading::Phong; }, 1.1e-2},
        {"gooch + silhouettes",
         [](RenderParams& p) {
             p.layers[0].style.shading = Shading::Gooch;
             p.layers[0].style.silhouettes.enabled = true;
         },
         1.1e-2},
        {"phong + gradient opacity",
         [](RenderParams& p) {
             p.layers[0].style.shading = Shading::Phong;
             p.layers[0].style.gradientOpacity = true;
         },
         1.1e-2}};
    for (const StyleCase& s : cases)
        for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
            for (bool ortho : {false, true}) {
                RenderParams params = viewOf(g, ortho);
                params.method = m;
                params.classification = Classification::Pre;
                params.sampleDistance = 1.2;  // coarse: the gradient turns within a segment
                s.apply(params);
                const Image gl = render(renderer, params, tf, &go).image;
                const Image ref = renderReference(referenceParams(params, g.spacing), tf, g.field(),
                                                  g.info().worldBox(), &go);
                const std::string what = fmt(s.name, " pre-integrated, ", methodOf(params),
                                             ortho ? ", orthographic" : ", perspective");
                EXPECT_GT(maxAlpha(ref), 0.2) << what;
                expectClose(gl, ref, s.bound, what);
                EXPECT_GE(psnr(gl, ref), 80.0) << what;
            }
}

// Every sample is drawn by exactly one brick, every normal is the same on both sides of a
// seam: the composite of 2..5 bricks equals the one-brick render up to float reassociation
// of the blend (~1e-6), for every style. A missing sample at a seam shows as ~1e-2; a normal
// computed from a clamped texture edge (ghosts too thin for the stencil) as ~1e-2 in the lit
// colour (measured by cutting the texture margin to half a voxel).
TEST(VolumeRenderer, KdBricksCompositeToTheOneBrickRenderInEveryStyle) {
    const Grid g = blobGrid();
    const GradientOpacity go = gradientRamp();
    VolumeRenderer& renderer = sharedRenderer();
    std::vector<StyleCase> cases = styleCases(g);
    cases.insert(cases.begin(), {"post", [](RenderParams&) {}, 0.0});
    cases.insert(cases.begin() + 1,
                 {"pre", [](RenderParams& p) { p.classification = Classification::Pre; }, 0.0});
    for (const StyleCase& s : cases)
        for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
            const TransferFunction tf = s.projection ? visibleTf() : rampTf(0.25, 0.6f);
            RenderParams params = viewOf(g, false);
            params.method = m;
            params.withDepth = true;
            s.apply(params);
            renderer.setBrick(wholeGrid(g), g.info());
            const Image one = shown(render(renderer, params, tf, &go).image, params, tf);
            for (int n : {2, 3, 5}) {
                const Image many =
                    shown(compositeBricks(renderer, g, n, params, tf, &go), params, tf);
                const std::string what = fmt(s.name, ", ", methodOf(params), ", ", n, " bricks");
                expectClose(one, many, kPostBound, what);
                long long depthDiffers = 0;
                for (int i = 0; i < params.width * params.height; ++i)
                    depthDiffers += std::abs(one.depth()[i] - many.depth()[i]) > 1e-4f &&
                                    !(one.depth()[i] == many.depth()[i]);
                EXPECT_EQ(depthDiffers, 0) << what;
            }
        }
}

// Silhouettes darken where the surface turns away from the viewer and leave the pixels that
// face it alone: on a sphere seen head-on, the rim darkens towards the silhouette colour and
// the centre, where n·V ≈ 1, stays exactly as it was.
TEST(VolumeRenderer, SilhouettesDarkenEdgesOnly) {
    const glm::ivec3 dims(41, 41, 41);
    const Grid g = sampleGrid(dims, glm::dvec3(-20.0), glm::dvec3(1.0), [](const glm::dvec3& p) {
        return std::clamp(1.0 - glm::length(p) / 16.0, 0.0, 1.0);
    });
    std::vector<glm::vec4> table(TransferFunction::kTableSize);
    for (int i = 0; i < TransferFunction::kTableSize; ++i)
        table[i] = glm::vec4(0.9f, 0.9f, 0.9f, i > 40 ? 0.9f : 0.0f);  // a solid shell
    const TransferFunction tf(0.0, 1.0, table);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params;
        params.width = params.height = 81;
        params.method = m;
        params.classification = Classification::Post;
        params.earlyTermination = 1.0f;
        params.camera.parallelProjection = true;
        params.camera.parallelScale = 20.0;
        params.camera.position = {0.0, 0.0, 100.0};
        params.camera.focalPoint = {0.0, 0.0, 0.0};
        params.sampleDistance = 0.5;
        params.layers[0].gradientEpsilon = 1e-4f;
        params.layers[0].style.silhouettes.gradient = 0.02f;  // |∇f| = 1/16 everywhere: m = 1
        const Image plain = render(renderer, params, tf).image;
        params.layers[0].style.silhouettes.enabled = true;
        const Image sil = render(renderer, params, tf).image;
        // Centre: the shell's front faces the viewer.
        EXPECT_EQ(sil.at(40, 40), plain.at(40, 40)) << methodOf(params);
        // The shell is where f = 40/1023, radius R = 15.37. Rays at 15 from the axis meet it
        // with |n·V| = sqrt(1 − (15/R)²) ≈ 0.22 < 0.4: darker. (81 pixels span 40 units.)
        int darker = 0, rim = 0;
        for (int y = 0; y < 81; ++y)
            for (int x = 0; x < 81; ++x) {
                const double r = std::hypot(x - 40.0, y - 40.0) * 40.0 / 81.0;
                if (r < 14.8 || r > 15.2 || !(plain.at(x, y).a > 0.5f)) continue;
                ++rim;
                darker += sil.at(x, y).r < plain.at(x, y).r - 0.05f;
            }
        EXPECT_GT(rim, 20);
        EXPECT_EQ(darker, rim) << methodOf(params);
    }
}

// Depth cueing is monotone in depth: the same blob moved away from the camera (fixed cue range)
// gets darker and fainter at every step.
TEST(VolumeRenderer, DepthCueingIsMonotoneInDepth) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params = viewOf(g, true);
        params.method = m;
        params.layers[0].style.depthCue.enabled = true;
        params.layers[0].style.depthCue.near = 20.0f;
        params.layers[0].style.depthCue.far = 200.0f;
        const glm::dvec3 back = glm::normalize(params.camera.position - params.camera.focalPoint);
        double lastLum = 1e9, lastAlpha = 1e9;
        for (double distance : {40.0, 70.0, 100.0, 130.0}) {
            params.camera.position = params.camera.focalPoint + back * distance;
            const Image im = render(renderer, params, tf).image;
            double lum = 0.0, alpha = 0.0;
            for (int i = 0; i < im.width() * im.height(); ++i) {
                lum += im.rgba()[i].r + im.rgba()[i].g + im.rgba()[i].b;
                alpha += im.rgba()[i].a;
            }
            EXPECT_LT(lum, lastLum) << methodOf(params) << " at " << distance;
            EXPECT_LT(alpha, lastAlpha) << methodOf(params) << " at " << distance;
            lastLum = lum, lastAlpha = alpha;
        }
    }
}

// MIP of a Gaussian: along each ray the maximum is exp(−d²/σ²) at the distance d of the ray
// from the centre. Bound: the samples miss the peak by at most Δs/2 along the ray, a loss of
// ≤ (Δs/2)²/σ² of the peak (f'' = 2/σ²·f), and the trilinear grid misses by ≤ h²/8·|f''|·3 axes
// ≈ 3·(2/σ²)/8: with σ = 6 and Δs = 0.25, h = 1: 4.3e-4 + 2.1e-2·e^... ≤ 0.022. A MIP that
// summed or composited would be off by far more; a missed brick by the whole peak.
TEST(VolumeRenderer, MipIsTheAnalyticMaximumAlongEachRay) {
    const double sigma = 6.0;
    const Grid g = sampleGrid(
        {31, 33, 29}, glm::dvec3(-15.0, -16.0, -14.0), glm::dvec3(1.0),
        [&](const glm::dvec3& p) { return std::exp(-glm::dot(p, p) / (sigma * sigma)); });
    const TransferFunction tf = rampTf(0.0, 1.0f);
    VolumeRenderer& renderer = sharedRenderer();
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
        for (int bricks : {1, 4}) {
            RenderParams params;
            params.width = params.height = 64;
            params.method = m;
            params.camera.parallelProjection = true;
            params.camera.parallelScale = 12.0;
            params.camera.position = {40.0, 25.0, 60.0};
            params.camera.focalPoint = {0.0, 0.0, 0.0};
            params.sampleDistance = 0.25;
            params.layers[0].style.projection = Projection::Mip;
            const Image raw = compositeBricks(renderer, g, bricks, params, tf);
            const CameraFrame f = cameraFrame(params.camera, 1.0);
            double worst = 0.0;
            for (int py = 0; py < 64; ++py)
                for (int px = 0; px < 64; ++px) {
                    const glm::dvec2 ndc = pixelNdc(px, py, 64, 64);
                    const glm::dvec3 a = f.pointAt(ndc, 0.0);
                    const glm::dvec3 d = glm::normalize(f.pointAt(ndc, 1.0) - a);
                    const glm::dvec3 closest = a - glm::dot(a, d) * d;  // centre at the origin
                    const double expected = std::exp(-glm::dot(closest, closest) / (sigma * sigma));
                    ASSERT_GT(raw.at(px, py).a, 0.0f) << px << "," << py;
                    worst = std::max(worst, std::abs(raw.at(px, py).r - expected));
                }
            std::cout << methodOf(params) << " MIP, " << bricks
                      << " bricks: max |MIP − analytic max| = " << worst << "\n";
            EXPECT_LT(worst, 0.022) << methodOf(params) << ", " << bricks << " bricks";
        }
}

// An isosurface of a sphere's distance field lands at the analytic radius: the depth channel
// is the first crossing, refined by the secant, within the trilinear interpolation error of the
// distance (Σ_a h_a²/8·|∂²r/∂x_a²| ≤ (1.0² + 1.2² + 0.9²)/(8·9) = 0.045 at r = R = 9), which along
// a ray meeting the surface at angle θ grows by 1/cos θ (≤ 1/0.71 for rays within 0.7·R of the
// centre): 0.063; the secant's residual is ~1e-6. A depth on the sample planes instead would be
// off by up to the step, 0.8.
TEST(VolumeRenderer, IsosurfaceOfASphereLandsAtTheAnalyticRadius) {
    const glm::ivec3 dims(30, 27, 33);
    const glm::dvec3 origin(1.0, -2.0, 0.5), spacing(1.0, 1.2, 0.9);
    const glm::dvec3 centre = origin + 0.5 * glm::dvec3(dims - 1) * spacing;
    const double radius = 9.0;
    const Grid g = sampleGrid(dims, origin, spacing, [&](const glm::dvec3& p) {
        return (radius - glm::length(p - centre)) / radius;
    });
    std::vector<glm::vec4> clear(TransferFunction::kTableSize, glm::vec4(0.0f));
    const TransferFunction tf(-1.0, 1.0, clear);  // nothing but the isosurface shows
    VolumeRenderer& renderer = sharedRenderer();
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice})
        for (bool ortho : {true, false}) {
            RenderParams params = viewOf(g, ortho, 64, 56);
            params.method = m;
            params.withDepth = true;
            params.sampleDistance = 0.8;
            params.layers[0].style.isoCount = 1;
            params.layers[0].style.iso[0] = {0.0f, glm::vec4(1.0f, 0.9f, 0.7f, 1.0f)};
            const Image im = compositeBricks(renderer, g, 3, params, tf);
            const CameraFrame frame = cameraFrame(params.camera, 64.0 / 56.0);
            int hits = 0;
            double worst = 0.0;
            for (int py = 0; py < params.height; ++py)
                for (int px = 0; px < params.width; ++px) {
                    const glm::dvec2 ndc = pixelNdc(px, py, params.width, params.height);
                    const glm::dvec3 a = frame.pointAt(ndc, 0.0);
                    const glm::dvec3 d = frame.pointAt(ndc, 1.0) - a;
                    const glm::dvec3 mm = a - centre;
                    const double qa = glm::dot(d, d), qb = 2.0 * glm::dot(mm, d);
                    const double closest2 = glm::dot(mm, mm) - qb * qb / (4.0 * qa);
                    const float got = im.depthAt(px, py);
                    if (closest2 > 1.1 * 1.1 * radius * radius) {
                        EXPECT_EQ(got, kNoDepth) << px << "," << py;
                    } else if (closest2 < 0.7 * 0.7 * radius * radius) {
                        const double disc =
                            qb * qb - 4.0 * qa * (glm::dot(mm, mm) - radius * radius);
                        const double tHit = (-qb - std::sqrt(disc)) / (2.0 * qa);
                        // Depth is view depth; the distance along the ray is depth·|d|.
                        worst = std::max(worst, std::abs(got - tHit) * std::sqrt(qa));
                        EXPECT_GT(im.at(px, py).a, 0.99f);
                        ++hits;
                    }
                }
            std::cout << methodOf(params) << (ortho ? " orthographic" : " perspective")
                      << ": isosurface within " << worst << " of the analytic sphere\n";
            EXPECT_GT(hits, 100);
            EXPECT_LT(worst, 0.065) << methodOf(params);
        }
}

// A clip plane parallel to the view removes exactly its half-space: pixels whose rays run in
// the removed side are empty, the others are the unclipped render bit for bit (capping off).
TEST(VolumeRenderer, AClipPlaneRemovesExactlyItsHalfSpace) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params;
        params.width = 80, params.height = 64;
        params.method = m;
        params.classification = Classification::Post;
        params.earlyTermination = 1.0f;
        params.camera.parallelProjection = true;
        params.camera.focalPoint = g.info().worldBox().center();
        params.camera.position = params.camera.focalPoint + glm::dvec3(0.0, 0.0, 80.0);
        params.camera.parallelScale = 20.0;
        params.sampleDistance = 0.5;
        params.opacityUnitDistance = 1.5;
        const Image full = render(renderer, params, tf).image;
        // Keep x ≥ centre.x + 2.3 (the image's x axis is world +x here).
        params.clip.planeCount = 1;
        params.clip.planes[0] = {params.camera.focalPoint + glm::dvec3(2.3, 0.0, 0.0),
                                 glm::dvec3(1.0, 0.0, 0.0)};
        params.clip.capping = false;
        const Image clipped = render(renderer, params, tf).image;
        const CameraFrame f = cameraFrame(params.camera, 80.0 / 64.0);
        int kept = 0, removed = 0;
        for (int py = 0; py < 64; ++py)
            for (int px = 0; px < 80; ++px) {
                const double x =
                    f.pointAt(pixelNdc(px, py, 80, 64), 0.0).x - params.clip.planes[0].point.x;
                if (x < 0.0) {
                    EXPECT_EQ(clipped.at(px, py), glm::vec4(0.0f)) << px << "," << py;
                    removed += full.at(px, py).a > 0.05f;
                } else {
                    EXPECT_EQ(clipped.at(px, py), full.at(px, py)) << px << "," << py;
                    kept += full.at(px, py).a > 0.05f;
                }
            }
        EXPECT_GT(kept, 100);
        EXPECT_GT(removed, 100);
    }
}

// Empty-space skipping changes nothing but the work: the same image as the full march, with
// fewer samples. Early termination at 0.99 changes each pixel by less than the 1% of opacity
// left behind it, and takes fewer samples still.
TEST(VolumeRenderer, SkippingAndEarlyTerminationSaveWorkNotPixels) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const TransferFunction core = rampTf(0.7, 0.9f);
    for (Classification c : {Classification::Post, Classification::Pre}) {
        RenderParams params = viewOf(g, false);
        params.classification = c;
        params.emptySpaceSkipping = false;
        const Rendered full = render(renderer, params, core, nullptr, true);
        params.emptySpaceSkipping = true;
        const Rendered skip = render(renderer, params, core, nullptr, true);
        expectClose(skip.image, full.image, 1e-6, fmt(classificationName(c), " skipping"));
        std::cout << classificationName(c) << ": samples " << full.counters.samples
                  << " without skipping, " << skip.counters.samples << " with\n";
        EXPECT_LT(skip.counters.samples * 2, full.counters.samples);
        EXPECT_LT(skip.rect.area(), full.rect.area());
        params.earlyTermination = 0.99f;
        const TransferFunction dense = rampTf(0.2, 1.0f);
        params.opacityUnitDistance = 0.3;
        const Rendered all = [&] {
            RenderParams q = params;
            q.earlyTermination = 1.0f;
            return render(renderer, q, dense, nullptr, true);
        }();
        const Rendered ert = render(renderer, params, dense, nullptr, true);
        EXPECT_GT(maxAlpha(all.image), 0.999);
        expectClose(ert.image, all.image, 0.0101, fmt(classificationName(c), " early termination"));
        std::cout << classificationName(c) << ": samples " << all.counters.samples
                  << " without early termination, " << ert.counters.samples << " with\n";
        EXPECT_LT(ert.counters.samples, all.counters.samples);
    }
}

// NaN voxels are transparent: wherever the trilinear stencil touches one, the sample is
// skipped, in the reference as in the shaders.
TEST(VolumeRenderer, SkipsNonFiniteSamplesLikeTheReference) {
    Grid g = blobGrid();
    for (int n = 0; n < 40; ++n) {
        const std::size_t i = (static_cast<std::size_t>(n) * 7919 + 12345) % g.values.size();
        g.values[i] = n % 3 == 0 ? std::numeric_limits<float>::infinity()
                                 : std::numeric_limits<float>::quiet_NaN();
    }
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params = viewOf(g, false);
        params.method = m;
        renderer.setBrick(wholeGrid(blobGrid()), g.info());
        const Image clean = render(renderer, params, tf).image;
        renderer.setBrick(wholeGrid(g), g.info());
        const Image gl = render(renderer, params, tf).image;
        EXPECT_GT(maxAbsDifference(gl, clean), 0.01) << "the non-finite voxels must show";
        const Image ref =
            renderReference(referenceParams(params, g.spacing), tf, g.field(), g.info().worldBox());
        for (int i = 0; i < gl.width() * gl.height(); ++i)
            ASSERT_TRUE(std::isfinite(gl.rgba()[i].r) && std::isfinite(gl.rgba()[i].a));
        expectClose(gl, ref, kPostBound, fmt(methodOf(params), " with NaN/Inf voxels"));
    }
}

// A perspective eye inside the volume: the brick covers the whole frame and samples start
// just in front of the eye.
TEST(VolumeRenderer, MatchesTheReferenceWithTheEyeInsideTheVolume) {
    const Grid g = blobGrid();
    const TransferFunction tf = rampTf(0.25, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params = viewOf(g, false);
        params.method = m;
        const glm::dvec3 centre = g.info().worldBox().center();
        params.camera.position = centre + glm::dvec3(3.1, -2.3, 9.7);
        params.camera.focalPoint = centre + glm::dvec3(0.4, 0.2, -1.0);
        params.camera.viewAngle = 70.0;
        const Image ref =
            renderReference(referenceParams(params, g.spacing), tf, g.field(), g.info().worldBox());
        renderer.setBrick(wholeGrid(g), g.info());
        const Rendered one = render(renderer, params, tf);
        EXPECT_EQ(one.rect, one.image.bounds());
        expectClose(one.image, ref, kPostBound, fmt(methodOf(params), " eye inside"));
        expectClose(one.image, compositeBricks(renderer, g, 4, params, tf), kPostBound,
                    fmt(methodOf(params), " eye inside, 4 bricks"));
    }
}

// Samples through the shared faces and the volume's faces: an orthographic view down −x with
// dyadic numbers puts samples exactly on the k-d seams (index 16.5, …) and on the volume's
// faces (index 0 and 32). Half-open ownership must draw a seam sample once, and the closed
// upper volume face must be drawn as the reference (closed box) does. (Measured: closing every
// upper face doubles the seam samples, 3e-3; opening the volume's upper face loses a plane,
// 1.4e-2.)
TEST(VolumeRenderer, SamplesOnSeamsAndFacesAreDrawnOnce) {
    const glm::ivec3 dims(33, 29, 31);
    const Grid g = sampleGrid(dims, {-4.0, 2.0, 5.0}, {0.5, 1.1, 1.3}, [&](const glm::dvec3& p) {
        return 0.3 + 0.2 * (p.x + 4.0) / 16.0 + 0.2 * (p.y - 2.0) / 30.8 +
               0.1 * std::sin(0.3 * p.z);
    });
    const TransferFunction tf = rampTf(0.0, 0.6f);
    VolumeRenderer& renderer = sharedRenderer();
    for (RenderMethod m : {RenderMethod::Raycast, RenderMethod::Slice}) {
        RenderParams params;
        params.width = 48;
        params.height = 40;
        params.method = m;
        params.classification = Classification::Post;
        params.earlyTermination = 1.0f;
        params.camera.parallelProjection = true;
        params.camera.focalPoint = g.info().worldBox().center();  // x = 4 exactly
        params.camera.position = params.camera.focalPoint + glm::dvec3(64.0, 0.0, 0.0);
        params.camera.viewUp = {0.0, 1.0, 0.0};
        params.camera.parallelScale = 25.0;
        params.sampleDistance = 0.25;  // planes at every half voxel along x: t = 56 … 72
        params.opacityUnitDistance = 1.5;
        renderer.setBrick(wholeGrid(g), g.info());
        const Image one = render(renderer, params, tf).image;
        const Image ref =
            renderReference(referenceParams(params, g.spacing), tf, g.field(), g.info().worldBox());
        expectClose(one, ref, kPostBound, fmt(methodOf(params), " axis-aligned"));
        for (int n = 2; n <= 5; ++n)
            expectClose(one, compositeBricks(renderer, g, n, params, tf), kPostBound,
                        fmt(methodOf(params), " axis-aligned, ", n, " bricks"));
    }
}

TEST(VolumeRenderer, SkipsBricksTheTransferFunctionHides) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    const RenderParams params = viewOf(g, false);
    // All-zero opacity.
    std::vector<glm::vec4> clear(TransferFunction::kTableSize, glm::vec4(1.0f, 0.5f, 0.2f, 0.0f));
    Rendered b = render(renderer, params, TransferFunction(0.0, 1.0, clear));
    EXPECT_TRUE(b.rect.empty());
    EXPECT_TRUE(b.counters.empty);
    // Opaque only above every value the brick holds (the blob peaks near 1.15).
    std::vector<glm::vec4> high = clear;
    for (int i = 0; i < TransferFunction::kTableSize; ++i)
        if (i > TransferFunction::kTableSize / 2) high[i].a = 1.0f;
    b = render(renderer, params, TransferFunction(0.0, 3.0, high));
    EXPECT_TRUE(b.rect.empty());
    // Sanity: the same brick under a visible TF draws something.
    b = render(renderer, params, rampTf(0.25, 0.6f));
    EXPECT_FALSE(b.rect.empty());
    EXPECT_GT(maxAlpha(b.image), 0.1);
}

TEST(VolumeRenderer, RejectsFramesBeyondTheGlLimits) {
    const Grid g = blobGrid();
    VolumeRenderer& renderer = sharedRenderer();
    renderer.setBrick(wholeGrid(g), g.info());
    RenderParams params = viewOf(g, false);
    params.width = 70000;
    comp::Frame frame;
    frame.width = params.width, frame.height = params.height;
    EXPECT_THROW(renderer.render(params, rampTf(0.25, 0.6f), nullptr, frame), Error);
}

}  // namespace
}  // namespace kdswap::node
