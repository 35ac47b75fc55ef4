// Marschner–Lobb golden test: kdswap's render of the 41³ sampled field against a reference
// that integrates the analytic function along the same rays at a step ten times finer.
//
// How the bound is derived: at 41³ the Marschner–Lobb field is famously under-sampled, so
// the intrinsic reconstruction error dominates and depends on the filter. The test computes
// that error for the baseline every renderer can reach — trilinear interpolation of the same
// 41³ samples, integrated along the same rays at the same fine step — and requires kdswap,
// both methods, native bricks (trilinear of the 41³ samples) and 256³ (Catmull–Rom, then
// trilinear), post- and pre-classified, at its own step, to be at least as close to the
// analytic image, less 1 dB for its coarser integration step. The PSNRs reached are
// printed (docs/PERFORMANCE.md quotes them). A renderer with a seam, a wrong sample position
// or a broken resampler falls far below the baseline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/log.h"
#include "src/reference_render.h"
#include "src/transfer_function.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

constexpr int kN = 41;
constexpr double kSpacing = 2.0 / (kN - 1);

// Trilinear interpolation of the field sampled on the kN³ grid over [−1,1]³.
double trilinearMl(const glm::dvec3& p) {
    const glm::dvec3 q = glm::clamp((p + 1.0) / kSpacing, 0.0, double(kN - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(q), kN - 2);
    const glm::dvec3 f = q - glm::dvec3(i0);
    auto sample = [](int x, int y, int z) {
        return marschnerLobb(glm::dvec3(x, y, z) * kSpacing - 1.0);
    };
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
        const double w = (dx ? f.x : 1 - f.x) * (dy ? f.y : 1 - f.y) * (dz ? f.z : 1 - f.z);
        v += w * sample(i0.x + dx, i0.y + dy, i0.z + dz);
    }
    return v;
}

TEST(Golden, MarschnerLobbAgainstTheAnalyticIntegral) {
    const std::string dir = freshDir("golden_ml");
    const std::string tfJson =
        R"([{"Name": "ml", "RGBPoints": [0, 0.1, 0.3, 1.0, 1, 1.0, 0.7, 0.2],
             "Points": [0, 0, 0.5, 0, 1, 0.6, 0.5, 0]}])";
    writeText(dir + "/tf.json", tfJson);
    RenderParams params;
    params.width = 128;
    params.height = 128;
    params.camera.position = {2.6, 1.9, 3.3};
    params.camera.focalPoint = {0.0, 0.0, 0.0};
    params.camera.viewUp = {0.0, 1.0, 0.0};
    params.camera.viewAngle = 30.0;
    params.sampleDistance = 0.02;
    params.opacityUnitDistance = kSpacing;
    const std::string args = "render --volume marschner-lobb:41 --tf " + dir +
                             "/tf.json --size 128x128 --camera-position 2.6,1.9,3.3 "
                             "--camera-focal-point 0,0,0 --camera-view-up 0,1,0 "
                             "--sample-distance 0.02 --opacity-unit-distance 0.05 "
                             "--early-termination 1 --quiet";

    const TransferFunction tf(parseTransferFunction(tfJson, "tf.json"));
    const Box3d box{glm::dvec3(-1.0), glm::dvec3(1.0)};
    // Every sample on both sides: early termination (≤ 1% of a pixel, tested in tests/node)
    // would blur what this test measures, the reconstruction.
    ReferenceParams fine =
        referenceParams(params, glm::dvec3(kSpacing), params.sampleDistance / 10.0);
    fine.earlyTermination = 1.0f;
    fine.classification = Classification::Post;  // at Δs/10 both converge to the same integral
    const Image analytic = renderReference(fine, tf, marschnerLobb, box);
    const Image baseline = renderReference(fine, tf, trilinearMl, box);
    const double baselinePsnr = psnr(analytic, baseline);
    std::printf("Marschner-Lobb 41^3: trilinear baseline PSNR %.2f dB\n", baselinePsnr);

    // Every method, brick resolution and classification at one render rank; the default
    // (ray casting, 256³, pre-integrated) also at 4 render ranks.
    struct Run {
        int np;
        const char* method;
        const char* res;
        const char* classification;
    };
    std::vector<Run> runs;
    for (const char* m : {"raycast", "slice"})
        for (const char* res : {"native", "256"})
            for (const char* c : {"post", "pre"}) runs.push_back({1, m, res, c});
    runs.push_back({5, "raycast", "256", "pre"});
    for (const Run& run : runs) {
        const std::string name =
            fmt(run.method, "_", run.res, "_", run.classification, "_np", run.np);
        const std::string out = dir + "/" + name + ".exr";
        const RunResult r = runKdswap(run.np,
                                      fmt(args, " --method ", run.method, " --brick-res ", run.res,
                                          " --classification ", run.classification, " --out ", out),
                                      300);
        ASSERT_EQ(r.status, 0) << r.output;
        const Image rendered = readImage(out);
        const double p = psnr(analytic, rendered);
        std::printf(
            "Marschner-Lobb 41^3: %s, %s bricks, %s-classified, %d render ranks: PSNR "
            "%.2f dB\n",
            run.method, run.res, run.classification, run.np == 1 ? 1 : run.np - 1, p);
        EXPECT_GE(p, baselinePsnr - 1.0) << name;
        if (p < baselinePsnr - 1.0)
            writeImage(dir + "/diff_" + name + ".png", differenceImage(analytic, rendered, 10.0f));
    }
}

}  // namespace
}  // namespace kdswap::test
