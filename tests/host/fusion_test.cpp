// Fused volumes, end to end against the CPU reference (src/reference_render.h,
// renderReference, written apart from the shaders): three co-registered volumes — A, a
// Gaussian blob on an axis-aligned grid (the scene grid); B, another blob on a rotated and
// mirrored grid inside it; C, a label map of a sphere cut into octants on A's grid — rendered
// by kdswap with every fusion mode, both render methods, one render rank, and by the reference
// from the analytic fields (C: the label of the nearest voxel). The reference integrates the
// same samples from the exact fields, so the renders differ only by B's reconstruction
// (Catmull–Rom through the rotation, then trilinear) and float rounding: measured 57–77 dB, max
// error ≤ 0.033, both methods. What the bound must catch: a mode's rule broken moves the fused
// pixels far more (measured: alternate's opacity not corrected for M steps 21 dB, intermix's
// colour not opacity-weighted 14 dB), and a label blended across a boundary moves those pixels
// by the distance between two table colours. Bound: PSNR ≥ 40 dB. The same renders at 3 and 8
// render ranks against the single-rank one (measured 141–148 dB: every sample is drawn by one
// brick from the same texels) are held to what a seam would break: a sample missed or drawn
// twice on a brick face moves its pixels by one sample's contribution (≥ 3e-3 for these
// tables), a line of them across the 96² image is ~70 dB; so max error ≤ 1e-3 and
// PSNR ≥ 90 dB. A label map alone shows, wherever a
// pixel's ray crosses one label only, that label's table colour.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "src/gradient_opacity.h"
#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/label_table.h"
#include "src/log.h"
#include "src/reference_render.h"
#include "src/transfer_function.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

constexpr int kSize = 96;
const glm::dvec3 kBlobA(20, 24, 24), kBlobB(28, 25, 21), kSphere(26, 24, 24);

double blob(glm::dvec3 w, glm::dvec3 c, double sigma) {
    const glm::dvec3 d = w - c;
    return std::exp(-glm::dot(d, d) / (2 * sigma * sigma));
}
double fieldA(glm::dvec3 w) { return blob(w, kBlobA, 6.0); }
double fieldB(glm::dvec3 w) { return blob(w, kBlobB, 3.0); }
// Octants of a sphere of radius 10, labels 1–8; 0 outside.
double labelAt(glm::dvec3 i) {
    const glm::dvec3 d = i - kSphere;
    if (glm::length(d) > 10.0) return 0.0;
    return 1.0 + (d.x > 0) + 2.0 * (d.y > 0) + 4.0 * (d.z > 0);
}

VolumeInfo gridA() {
    VolumeInfo a;
    a.dims = glm::ivec3(49);
    return a;
}

// D: B's field on a sub-box of A's grid (axis-aligned, on A's texels), so that where it has
// values is the same box for the renderer and the reference.
VolumeInfo gridD() {
    VolumeInfo d;
    d.dims = glm::ivec3(25);
    d.origin = glm::dvec3(14, 12, 10);
    return d;
}

VolumeInfo gridB() {
    VolumeInfo b;
    b.dims = glm::ivec3(25);
    const double p = 30 * M_PI / 180, q = 20 * M_PI / 180;
    const glm::dmat3 rz(glm::dvec3(std::cos(p), std::sin(p), 0),
                        glm::dvec3(-std::sin(p), std::cos(p), 0), glm::dvec3(0, 0, 1));
    const glm::dmat3 rx(glm::dvec3(1, 0, 0), glm::dvec3(0, std::cos(q), std::sin(q)),
                        glm::dvec3(0, -std::sin(q), std::cos(q)));
    b.direction =
        rz * rx * glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    b.origin = glm::dvec3(24.0) - b.direction * glm::dvec3(12.0);
    return b;
}

void write(const std::string& path, const VolumeInfo& info, double (*f)(glm::dvec3), bool index) {
    VolumeRegion data;
    data.box = info.indexBox();
    for (int z = 0; z < info.dims.z; ++z)
        for (int y = 0; y < info.dims.y; ++y)
            for (int x = 0; x < info.dims.x; ++x) {
                const glm::dvec3 i(x, y, z);
                data.values.push_back(static_cast<float>(f(index ? i : info.worldFromIndex(i))));
            }
    NiftiWriteOptions options;
    options.useSform = true;
    writeNifti(path, info, data, options);
}

const char* kTfA =
    R"([{"RGBPoints": [0, 1, 0.3, 0.1, 1, 1, 0.8, 0.2], "Points": [0.15, 0, 0.5, 0, 1, 0.6, 0.5, 0]}])";
const char* kTfB =
    R"([{"RGBPoints": [0, 0.1, 0.9, 0.3, 1, 0.3, 1, 0.9], "Points": [0.15, 0, 0.5, 0, 1, 0.8, 0.5, 0]}])";
const char* kWeight = R"({"Points": [0.2, 0, 0.5, 0, 0.5, 1, 0.5, 0]})";

class GoldenFusion : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = freshDir("fusion");
        write(dir_ + "/a.nii", gridA(), fieldA, false);
        write(dir_ + "/b.nii", gridB(), fieldB, false);
        write(dir_ + "/c.nii", gridA(), labelAt, true);
        write(dir_ + "/d.nii", gridD(), fieldB, false);
        writeText(dir_ + "/tfa.json", kTfA);
        writeText(dir_ + "/tfb.json", kTfB);
        writeText(dir_ + "/weight.json", kWeight);
    }
    static std::string dir_;

    // kdswap's render of `volumes` (each "--volume FILE flags…") with the shared camera.
    static Image render(int np, const std::string& volumes, const std::string& extra,
                        const std::string& name) {
        const std::string out = fmt(dir_, "/", name, "_np", np, ".exr");
        const RunResult r = runKdswap(
            np,
            fmt("render ", volumes, " ", extra, " --brick-res native --size ", kSize, "x", kSize,
                " --camera-position 70,-20,60 --camera-focal-point 24,24,24"
                " --camera-view-up 0,0,1 --view-angle 35 --sample-distance 0.5"
                " --opacity-unit-distance 1 --early-termination 1 --quiet --out ",
                out),
            300);
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
        return fileExists(out) ? readImage(out) : Image();
    }

    static ReferenceParams referenceParams() {
        ReferenceParams p;
        p.camera.position = {70, -20, 60};
        p.camera.focalPoint = {24, 24, 24};
        p.camera.viewUp = {0, 0, 1};
        p.camera.viewAngle = 35;
        p.width = p.height = kSize;
        p.sampleDistance = 0.5;
        p.opacityUnitDistance = 1.0;
        p.gradientStep = glm::dvec3(1.0);
        return p;
    }

    static ReferenceLayer layerA() {
        ReferenceLayer l;
        l.field = fieldA;
        l.worldBox = gridA().worldBox();
        l.tf = TransferFunction(parseTransferFunction(kTfA, "tfa"));
        return l;
    }
    static ReferenceLayer layerB() {
        ReferenceLayer l;
        const VolumeInfo b = gridB();
        l.field = fieldB;
        l.worldBox = b.worldBox();
        // Only inside B's own grid (its box is rotated; NaN elsewhere, as the renderer's).
        l.field = [b](glm::dvec3 w) {
            const glm::dvec3 i = b.indexFromWorld(w);
            const bool in = glm::all(glm::greaterThanEqual(i, glm::dvec3(0.0))) &&
                            glm::all(glm::lessThanEqual(i, glm::dvec3(b.dims - 1)));
            return in ? fieldB(w) : std::nan("");
        };
        l.tf = TransferFunction(parseTransferFunction(kTfB, "tfb"));
        return l;
    }
    static ReferenceLayer layerC(double opacity) {
        ReferenceLayer l;
        l.label = true;
        l.field = [](glm::dvec3 w) { return labelAt(glm::round(w)); };
        l.worldBox = gridA().worldBox();
        l.labels = labelRgba(LabelTable{}, 9, {}, opacity);
        return l;
    }

    // Surfaces: a pixel on an opaque surface's silhouette (its opacity in the reference more
    // than 0.25 from a neighbour's) is hit or missed by a shift of the surface far below a
    // voxel, which the exact field and the reconstructed one differ by; such pixels are left out
    // of the comparison against the reference, and at least half of the covered ones remain.
    void compare(const std::string& name, const std::string& volumes, const std::string& extra,
                 Image want, bool rankInvariance, bool surfaces = false, double bound = 40.0) {
        const Image rendered = render(2, volumes, extra, name);
        Image got = rendered;
        ASSERT_EQ(got.width(), kSize) << name;
        double alpha = 0.0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) alpha += want.at(x, y).a;
        ASSERT_GT(alpha / (kSize * kSize), 0.03) << name << ": the reference is nearly empty";
        if (surfaces) {
            const Image reference = want;
            int rims = 0, covered = 0;
            for (int y = 1; y < kSize - 1; ++y)
                for (int x = 1; x < kSize - 1; ++x) {
                    const float a0 = reference.at(x, y).a;
                    covered += a0 > 0.01f;
                    bool rim = false;
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                            rim = rim || std::abs(reference.at(x + dx, y + dy).a - a0) > 0.25f;
                    if (!rim) continue;
                    ++rims;
                    want.at(x, y) = got.at(x, y) = glm::vec4(0.0f);
                }
            std::printf("%s: %d silhouette pixels of %d covered left out\n", name.c_str(), rims,
                        covered);
            EXPECT_LE(rims, covered / 2) << name;
        }
        const double p = psnr(want, got), e = maxAbsDifference(want, got);
        std::printf("%s: against the reference %.1f dB, max error %.4f\n", name.c_str(), p, e);
        EXPECT_GE(p, bound) << name;
        if (p < bound) {
            writeImage(fmt(dir_, "/", name, "_reference.png"), want);
            writeImage(fmt(dir_, "/", name, "_diff.png"), differenceImage(want, got, 10.0f));
        }
        if (!rankInvariance) return;
        for (int np : {4, 9}) {
            const Image n = render(np, volumes, extra, name);
            const double q = psnr(rendered, n), qe = maxAbsDifference(rendered, n);
            std::printf("%s: %d render ranks against 1: %.1f dB, max error %.2g\n", name.c_str(),
                        np - 1, q, qe);
            EXPECT_GE(q, 90.0) << name << " np " << np;
            EXPECT_LE(qe, 1e-3) << name << " np " << np;
        }
    }

    static std::string a() { return "--volume " + dir_ + "/a.nii --tf " + dir_ + "/tfa.json"; }
    static std::string b() { return " --volume " + dir_ + "/b.nii --tf " + dir_ + "/tfb.json"; }
    static std::string c(double opacity) {
        return fmt(" --volume ", dir_, "/c.nii --label --label-opacity ", opacity);
    }
};
std::string GoldenFusion::dir_;

TEST_F(GoldenFusion, EveryModeMatchesTheReference) {
    const ReferenceParams p = referenceParams();
    for (const char* method : {"raycast", "slice"}) {
        const std::string m = fmt(" --method ", method);
        const bool ranks = std::string(method) == "raycast";
        compare(fmt("intermix_", method), a() + b() + c(0.4), "--fusion intermix" + m,
                renderReference(p, {layerA(), layerB(), layerC(0.4)}, Fusion::Intermix), ranks);
        compare(fmt("alternate_", method), a() + b(), "--fusion alternate" + m,
                renderReference(p, {layerA(), layerB()}, Fusion::Alternate), ranks);
        compare(fmt("priority_", method), a() + b() + c(0.4), "--fusion priority" + m,
                renderReference(p, {layerA(), layerB(), layerC(0.4)}, Fusion::Priority), ranks);
        compare(fmt("channels_", method), a() + b() + c(0.4), "--fusion channels" + m,
                renderReference(p, {layerA(), layerB(), layerC(0.4)}, Fusion::Channels), ranks);
        ReferenceLayer weighted = layerB();
        weighted.weightBy = 0;
        const std::vector<OpacityPoint> points = parseOpacityPoints(kWeight, "weight");
        weighted.weight = [points](double v) { return evaluateOpacity(points, v); };
        compare(fmt("weight_", method), a() + b() + " --weight-by 1:" + dir_ + "/weight.json",
                "--fusion weight" + m, renderReference(p, {layerA(), weighted}, Fusion::Weight),
                ranks);
    }
}

// Fused projections: every volume's values projected along the ray, then classified and fused
// once on the host. MIP over A, B and the labels by intermix; over A and D (a sub-box) with a
// table opaque from the lowest values, where rays that miss D's box must show A alone, not D's
// colour of 0; MinIP by priority and the average by channels with that table, so that they show.
// Same bound as the composite modes: a value taken from the wrong volume, or a missing one
// counted as 0, moves whole regions by table colours (measured: D's missing value as 0, 19 dB).
// (B's rotated box is not used with that table: where its values begin differs by up to a texel
// between the resampled texture and the exact field, a ring the table would show.)
TEST_F(GoldenFusion, ProjectionsMatchTheReference) {
    const char* tf =
        R"([{"RGBPoints": [0, 0.2, 0.4, 1, 1, 1, 1, 0.3], "Points": [0, 0.3, 0.5, 0, 1, 0.9, 0.5, 0]}])";
    writeText(dir_ + "/tfp.json", tf);
    const ReferenceParams p = referenceParams();
    const auto projected = [&](ReferenceLayer l, Projection projection, bool table) {
        if (table) l.tf = TransferFunction(parseTransferFunction(tf, "tfp"));
        l.style.projection = projection;
        return l;
    };
    const std::string pa = "--volume " + dir_ + "/a.nii --tf " + dir_ + "/tfp.json";
    const std::string pb = " --volume " + dir_ + "/b.nii --tf " + dir_ + "/tfp.json";
    for (const char* method : {"raycast", "slice"}) {
        const std::string m = fmt(" --method ", method);
        const bool ranks = std::string(method) == "raycast";
        const auto with = [](const std::string& volumes, const char* projection) {
            std::string out;
            for (std::size_t at = 0, next; at < volumes.size(); at = next) {
                next = volumes.find(" --volume ", at + 1);
                if (next == std::string::npos) next = volumes.size();
                out += volumes.substr(at, next - at) + " --projection " + projection;
            }
            return out;
        };
        ReferenceLayer d = layerA();
        d.field = fieldB;
        d.worldBox = gridD().worldBox();
        compare(fmt("mip_missing_", method),
                with(pa + " --volume " + dir_ + "/d.nii --tf " + dir_ + "/tfp.json", "mip"),
                "--fusion intermix" + m,
                renderReference(p,
                                {projected(layerA(), Projection::Mip, true),
                                 projected(d, Projection::Mip, true)},
                                Fusion::Intermix),
                false);
        compare(fmt("mip_intermix_", method), with(a() + b() + c(0.4), "mip"),
                "--fusion intermix" + m,
                renderReference(p,
                                {projected(layerA(), Projection::Mip, false),
                                 projected(layerB(), Projection::Mip, false),
                                 projected(layerC(0.4), Projection::Mip, false)},
                                Fusion::Intermix),
                ranks);
        compare(fmt("minip_priority_", method), with(pa + pb, "minip"), "--fusion priority" + m,
                renderReference(p,
                                {projected(layerA(), Projection::Minip, true),
                                 projected(layerB(), Projection::Minip, true)},
                                Fusion::Priority),
                ranks);
        compare(fmt("average_channels_", method), with(pa + pb, "average"), "--fusion channels" + m,
                renderReference(p,
                                {projected(layerA(), Projection::Average, true),
                                 projected(layerB(), Projection::Average, true)},
                                Fusion::Channels),
                false);
    }
}

// Isosurfaces of fused volumes: each volume's own, lit by its own shading (A's Gooch, B's none:
// Phong) and gradient, composited nearest first before the fused sample behind them, whatever
// the mode. A's surface at 0.6 (its volume transparent), B's at 0.5 inside B's volume; with
// intermix and alternate. Silhouette pixels left out (compare), measured 48–50 dB; what the
// bound must catch: A's surface lit by Phong instead of its Gooch tones 38 dB, a surface lit by
// the other volume's gradient 38–39 dB. Bound: 44 dB.
TEST_F(GoldenFusion, IsosurfacesMatchTheReference) {
    const char* clear =
        R"([{"RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1], "Points": [0, 0, 0.5, 0, 1, 0, 0.5, 0]}])";
    writeText(dir_ + "/clear.json", clear);
    const ReferenceParams p = referenceParams();
    ReferenceLayer isoA = layerA(), isoB = layerB();
    isoA.tf = TransferFunction(parseTransferFunction(clear, "clear"));
    isoA.style.shading = Shading::Gooch;
    isoA.gradientEpsilon = 1e-3 * (isoA.tf.rangeMax() - isoA.tf.rangeMin());
    isoA.style.isoCount = 1;
    isoA.style.iso[0] = {0.6f, glm::vec4(1.0f, 0.8f, 0.3f, 0.7f)};
    isoB.style.isoCount = 1;
    isoB.style.iso[0] = {0.5f, glm::vec4(0.3f, 0.5f, 1.0f, 0.9f)};
    const std::string volumes = "--volume " + dir_ + "/a.nii --tf " + dir_ +
                                "/clear.json --shading gooch --iso 0.6:1,0.8,0.3,0.7" + b() +
                                " --iso 0.5:0.3,0.5,1,0.9";
    for (const char* method : {"raycast", "slice"}) {
        const std::string m = fmt(" --method ", method);
        const bool ranks = std::string(method) == "raycast";
        compare(fmt("iso_intermix_", method), volumes, "--fusion intermix" + m,
                renderReference(p, {isoA, isoB}, Fusion::Intermix), ranks, true, 44.0);
        compare(fmt("iso_alternate_", method), volumes, "--fusion alternate" + m,
                renderReference(p, {isoA, isoB}, Fusion::Alternate), false, true, 44.0);
    }
}

// Each volume its own style: A lit (Phong), B flat; then A Gooch-toned with gradient opacity
// (opaque only where |∇f| is large: the blob's flanks), B lit; then A's gradient opacity alone.
// Measured 57–59 dB; A's gradient opacity ignored when A is unlit (a bug this caught) 40 dB.
// Bound: 50 dB.
TEST_F(GoldenFusion, EachVolumeKeepsItsOwnStyle) {
    ReferenceParams p = referenceParams();
    ReferenceLayer lit = layerA();
    lit.style.shading = Shading::Phong;
    // The host's rule: no normal below 0.1% of the transfer function's range per voxel.
    lit.gradientEpsilon = 1e-3 * (lit.tf.rangeMax() - lit.tf.rangeMin());
    compare("styles", a() + " --shading phong" + b(), "--fusion intermix",
            renderReference(p, {lit, layerB()}, Fusion::Intermix), false, false, 50.0);

    const char* points = R"({"Points": [0, 0, 0.5, 0, 0.08, 1, 0.5, 0]})";
    writeText(dir_ + "/go.json", points);
    const GradientOpacity go = makeGradientOpacity(parseOpacityPoints(points, "go"));
    ReferenceLayer tone = layerA();
    tone.style.shading = Shading::Gooch;
    tone.style.gradientOpacity = true;
    tone.gradientOpacity = &go;
    tone.gradientEpsilon = lit.gradientEpsilon;
    ReferenceLayer litB = layerB();
    litB.style.shading = Shading::Phong;
    litB.gradientEpsilon = 1e-3 * (litB.tf.rangeMax() - litB.tf.rangeMin());
    compare(
        "styles_go",
        a() + " --shading gooch --gradient-opacity " + dir_ + "/go.json" + b() + " --shading phong",
        "--fusion intermix", renderReference(p, {tone, litB}, Fusion::Intermix), false, false,
        50.0);
    // A denser volume beside a plain one: each takes its own density from its own flags.
    ReferenceLayer dense = layerA();
    dense.style.density = 3.0f;
    compare("styles_density", a() + " --density 3" + b(), "--fusion intermix",
            renderReference(p, {dense, layerB()}, Fusion::Intermix), false);
    // Gradient opacity alone, unlit.
    ReferenceLayer faded = tone;
    faded.style.shading = Shading::None;
    compare("styles_go_flat", a() + " --gradient-opacity " + dir_ + "/go.json" + b(),
            "--fusion intermix", renderReference(p, {faded, layerB()}, Fusion::Intermix), false,
            false, 50.0);
}

// A label map alone, seen along z with the lower half clipped away, so that each ray crosses
// one octant (labels 5–8): where the 5×5 pixels around a pixel all lie over the same octant,
// the pixel's straight colour is that label's generated table colour (up to float rounding;
// a neighbour's colour is ≥ 0.1 away).
TEST_F(GoldenFusion, LabelPixelsTakeTheirTableColour) {
    const std::string out = dir_ + "/labels.exr";
    const RunResult r = runKdswap(
        2,
        "render --volume " + dir_ +
            "/c.nii --label --brick-res native --size 96x96 --parallel-scale 26"
            " --camera-position 24,24,100 --camera-focal-point 24,24,24 --camera-view-up 0,1,0"
            " --clip-plane 0,0,24.5,0,0,1 --early-termination 1 --quiet --out " +
            out,
        120);
    ASSERT_EQ(r.status, 0) << r.output;
    const Image im = readImage(out);
    // Pixel → world (orthographic, half-height 26 over 96 pixels, centred on x = y = 24).
    const auto worldOf = [](int px, int py) {
        const double s = 2.0 * 26.0 / kSize;
        return glm::dvec2(24.0 + (px + 0.5 - kSize / 2.0) * s, 24.0 - (py + 0.5 - kSize / 2.0) * s);
    };
    int checked = 0;
    for (int py = 1; py < kSize - 1; ++py)
        for (int px = 1; px < kSize - 1; ++px) {
            const glm::vec4 c = im.at(px, py);
            if (c.a < 0.05f) continue;
            // The label under this pixel's ray (z ≥ 24.5 kept: the upper octants, 5–8) must be
            // the same 2 pixels around, else the pixel is on a boundary.
            const glm::dvec2 w = worldOf(px, py);
            const double s = 2.0 * 26.0 / kSize;
            const int label = 5 + (w.x > kSphere.x + 0.5) + 2 * (w.y > kSphere.y + 0.5);
            bool alone = true;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx) {
                    const glm::dvec2 n = w + s * glm::dvec2(dx, -dy);
                    alone = alone &&
                            (5 + (n.x > kSphere.x + 0.5) + 2 * (n.y > kSphere.y + 0.5)) == label;
                }
            if (!alone) continue;
            const glm::vec3 want = generatedLabelColour(label);
            const glm::vec3 got = glm::vec3(c) / c.a;
            EXPECT_LT(glm::length(got - want), 2e-3)
                << "pixel " << px << "," << py << " label " << label;
            ++checked;
        }
    EXPECT_GT(checked, 500);
}

// --hidden loads a volume without drawing it: alone it leaves the image empty, and beside a
// visible one the render equals that one's alone.
TEST_F(GoldenFusion, HiddenVolumesDrawNothing) {
    const Image none = render(2, a() + " --hidden", "", "hidden_alone");
    ASSERT_EQ(none.width(), kSize);
    EXPECT_EQ(maxAbsDifference(none, Image(kSize, kSize)), 0.0);
    const Image both = render(2, a() + b() + " --hidden", "--fusion intermix", "hidden_b");
    ASSERT_EQ(both.width(), kSize);
    const ReferenceParams p = referenceParams();
    const Image want = renderReference(p, {layerA()}, Fusion::Intermix);
    EXPECT_GE(psnr(want, both), 40.0);
}

// A time series: a blob of σ = 4 voxels moving +2 voxels along x per step, as files
// (t_%02d.nii) and as one 4D NIfTI file.
class GoldenSeries : public ::testing::Test {
  protected:
    static constexpr int kSteps = 5;
    static glm::dvec3 centreAt(int step) { return glm::dvec3(12.0 + 2.0 * step, 16.0, 16.0); }
    static void SetUpTestSuite() {
        dir_ = freshDir("series");
        VolumeInfo info;
        info.dims = glm::ivec3(33);
        VolumeRegion all;
        all.box = info.indexBox();
        for (int s = 0; s < kSteps; ++s) {
            VolumeRegion one;
            one.box = info.indexBox();
            for (int z = 0; z < 33; ++z)
                for (int y = 0; y < 33; ++y)
                    for (int x = 0; x < 33; ++x)
                        one.values.push_back(
                            static_cast<float>(blob(glm::dvec3(x, y, z), centreAt(s), 4.0)));
            writeNifti(fmt(dir_, "/t_", s < 10 ? "0" : "", s, ".nii"), info, one);
            all.values.insert(all.values.end(), one.values.begin(), one.values.end());
        }
        NiftiWriteOptions four;
        four.steps = kSteps;
        writeNifti(dir_ + "/t4d.nii", info, all, four);
        Hdf5WriteOptions series;  // (t, z, y, x), a chunk 16 voxels deep within each step
        series.steps = kSteps;
        series.chunk = glm::ivec3(16);
        series.deflate = 4;
        writeHdf5(dir_ + "/t4d.h5", info, all, series);
        writeText(
            dir_ + "/white.json",
            R"([{"RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1], "Points": [0.05, 0, 0.5, 0, 1, 0.5, 0.5, 0]}])");
    }
    static std::string dir_;
    static std::string view() {
        return " --brick-res native --size 64x64 --parallel-scale 17 --camera-position 16,16,80"
               " --camera-focal-point 16,16,16 --camera-view-up 0,1,0 --early-termination 1"
               " --quiet --tf " +
               dir_ + "/white.json";
    }
    static RunResult run(int np, const std::string& args) {
        return runKdswap(np, "render " + args, 120);
    }
};
std::string GoldenSeries::dir_;

// Frames that run over the steps show exactly the steps rendered one by one, from files, a
// 4D NIfTI or a 4D HDF5 dataset, on 1 and 3 render ranks; a step change re-reads only the series.
TEST_F(GoldenSeries, FramesOverStepsShowEachStep) {
    for (int np : {2, 4}) {
        const RunResult seq = run(np, "--volume " + dir_ +
                                          "/t_%02d.nii --time 1 --frames 3 "
                                          "--time-per-frame 1" +
                                          view() + " --out " + dir_ + "/seq.exr");
        ASSERT_EQ(seq.status, 0) << seq.output;
        const RunResult four = run(np, "--volume " + dir_ +
                                           "/t4d.nii --time 1 --frames 3 "
                                           "--time-per-frame 1" +
                                           view() + " --out " + dir_ + "/four.exr");
        ASSERT_EQ(four.status, 0) << four.output;
        const RunResult hdf5 = run(np, "--volume " + dir_ +
                                           "/t4d.h5 --time 1 --frames 3 "
                                           "--time-per-frame 1" +
                                           view() + " --out " + dir_ + "/hdf5.exr");
        ASSERT_EQ(hdf5.status, 0) << hdf5.output;
        for (int f = 0; f < 3; ++f) {
            const std::string one = fmt(dir_, "/one_", f, ".exr");
            const RunResult r = run(
                np, fmt("--volume ", dir_, "/t_%02d.nii --time ", f + 1, view(), " --out ", one));
            ASSERT_EQ(r.status, 0) << r.output;
            const Image want = readImage(one);
            const Image a = readImage(fmt(dir_, "/seq_000", f, ".exr"));
            const Image b = readImage(fmt(dir_, "/four_000", f, ".exr"));
            EXPECT_EQ(maxAbsDifference(want, a), 0.0) << "np " << np << " frame " << f;
            EXPECT_EQ(maxAbsDifference(want, b), 0.0) << "np " << np << " frame " << f;
            const Image c = readImage(fmt(dir_, "/hdf5_000", f, ".exr"));
            EXPECT_EQ(maxAbsDifference(want, c), 0.0) << "np " << np << " frame " << f << " (.h5)";
            // The steps differ: the blob moved by 2 voxels.
            if (f > 0) {
                EXPECT_GT(maxAbsDifference(a, readImage(fmt(dir_, "/seq_000", f - 1, ".exr"))),
                          0.05);
            }
        }
    }
}

// Temporal enhancement on the moving blob, seen along z: |∂f/∂t| = |v·∇f| is large on the
// rims ahead of and behind the motion (x = centre ± σ) and zero at the centre and on the
// rims beside it (y = centre ± σ), so only the moving rims turn red. The blob is white: the
// red excess r − (g + b)/2 of a pixel's straight colour is the enhancement alone.
TEST_F(GoldenSeries, TemporalEnhancementLightsTheMovingRim) {
    for (int np : {2, 4}) {
        const std::string out = fmt(dir_, "/temporal_np", np, ".exr");
        const RunResult r = run(np, "--volume " + dir_ +
                                        "/t_%02d.nii --time 2 --temporal "
                                        "--temporal-color 1,0,0 --temporal-rate-max 0.3" +
                                        view() + " --out " + out);
        ASSERT_EQ(r.status, 0) << r.output;
        const Image im = readImage(out);
        // World x, y → pixel: 64 pixels over 34 world units centred on 16.
        const auto excess = [&](double x, double y) {
            const int px = static_cast<int>((x - 16.0) / (34.0 / 64) + 32.0);
            const int py = static_cast<int>(32.0 - (y - 16.0) / (34.0 / 64));
            const glm::vec4 c = im.at(px, py);
            EXPECT_GT(c.a, 0.05f) << "pixel " << px << "," << py << " shows nothing";
            const glm::vec3 s = glm::vec3(c) / std::max(c.a, 1e-6f);
            return s.r - 0.5f * (s.g + s.b);
        };
        const glm::dvec3 c = centreAt(2);
        const float centre = excess(c.x, c.y);
        const float ahead = excess(c.x + 4.0, c.y), behind = excess(c.x - 4.0, c.y);
        const float beside = excess(c.x, c.y + 4.0);
        std::printf("np %d: red excess centre %.3f, ahead %.3f, behind %.3f, beside %.3f\n", np,
                    centre, ahead, behind, beside);
        EXPECT_GT(ahead, centre + 0.2f);
        EXPECT_GT(behind, centre + 0.2f);
        EXPECT_GT(ahead, beside + 0.2f);
        EXPECT_LT(centre, 0.1f);
    }
}

}  // namespace
}  // namespace kdswap::test
