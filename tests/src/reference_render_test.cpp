// The CPU reference renderer against closed forms: a constant field in a box seen down an
// axis accumulates α = 1 − (1 − α0)^(n·Δs/u) over the n planes inside the box, and the
// depth channel is the first of those planes.
#include "src/reference_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace kdswap {
namespace {

TransferFunction constantTf(glm::vec4 rgba) {
    return TransferFunction(0.0, 1.0, std::vector<glm::vec4>(TransferFunction::kTableSize, rgba));
}

TEST(ReferenceRender, ConstantSlabMatchesTheClosedForm) {
    const Box3d box{{-1.0, -1.0, -2.0}, {1.0, 1.0, 1.0}};
    const glm::vec4 c(0.2f, 0.4f, 0.8f, 0.3f);
    ReferenceParams p;
    p.width = 16;
    p.height = 12;
    p.camera.position = {0.0, 0.0, 10.0};
    p.camera.focalPoint = {0.0, 0.0, 0.0};
    p.camera.parallelProjection = true;
    p.camera.parallelScale = 0.7;  // half width 0.93: every ray crosses the box
    p.sampleDistance = 0.25;
    p.opacityUnitDistance = 0.5;
    p.withDepth = true;
    p.depthThreshold = 0.1f;
    const Image im = renderReference(
        p, constantTf(c), [](const glm::dvec3&) { return 0.5; }, box);
    // View depths 9 … 12 inside the box: planes t = 9, 9.25, …, 12 (closed box): 13.
    const int n = 13;
    const double alpha = 1.0 - std::pow(1.0 - c.a, n * p.sampleDistance / p.opacityUnitDistance);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const glm::vec4 v = im.at(x, y);
            EXPECT_NEAR(v.a, alpha, 1e-6);
            EXPECT_NEAR(v.r, c.r * alpha, 1e-6);
            EXPECT_NEAR(v.b, c.b * alpha, 1e-6);
            EXPECT_EQ(im.depthAt(x, y), 9.0f);
        }
}

// A thin slab z ∈ [−0.05, 0.05] straddling one plane, seen in perspective: each pixel takes
// exactly one sample, with exponent density·Δs·stepScale/u. Each pixel's opacity, and what
// 1 − 0.6^(density·0.5·stepScale) makes of it.
void expectOneSlabSample(float density) {
    const Box3d box{{-50.0, -50.0, -0.05}, {50.0, 50.0, 0.05}};
    const glm::vec4 c(1.0f, 1.0f, 1.0f, 0.4f);
    ReferenceParams p;
    p.width = 9;
    p.height = 7;
    p.camera.position = {0.0, 0.0, 4.0};
    p.camera.viewAngle = 60.0;
    p.sampleDistance = 0.5;
    p.style.density = density;
    const Image im = renderReference(
        p, constantTf(c), [](const glm::dvec3&) { return 0.5; }, box);
    const CameraFrame f = cameraFrame(p.camera, 9.0 / 7.0);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const double s = f.stepScale(pixelNdc(x, y, p.width, p.height));
            EXPECT_NEAR(im.at(x, y).a, 1.0 - std::pow(0.6, density * 0.5 * s), 1e-6);
        }
}

TEST(ReferenceRender, PerspectiveCorrectsForTheRayLength) { expectOneSlabSample(1.0f); }

// A volume's density multiplies each step's exponent: the slab's one sample takes
// α = 1 − (1 − α0)^(density·Δs·stepScale/u).
TEST(ReferenceRender, DensityScalesEachStepsOpacity) { expectOneSlabSample(2.5f); }

TEST(ReferenceRender, NonFiniteSamplesAreTransparent) {
    const Box3d box{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}};
    ReferenceParams p;
    p.width = 8;
    p.height = 8;
    p.camera.position = {0.0, 0.0, 5.0};
    const Image im = renderReference(
        p, constantTf(glm::vec4(1.0f)), [](const glm::dvec3&) { return std::nan(""); }, box);
    EXPECT_EQ(maxAbsDifference(im, Image(8, 8)), 0.0);
}

}  // namespace
}  // namespace kdswap
