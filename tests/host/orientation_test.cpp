// The camera model end to end, against a closed form written here, not the renderer's camera
// code: a small blob at world (0.5, 0.3, 0.4) in [−1, 1]³, seen orthographically (parallel
// scale 1) from +z with view up +y, must land in the written PNG where a hand projection puts
// it — right of centre and above it (image row 0 is the top) — and after a +90° azimuth (the
// camera turned right-handedly about +y, to +x, looking down −x) its screen x is −z: left of
// centre. A mirrored or flipped image, swapped axes, a wrong parallel scale or an orbit turning
// the other way moves the blob's centroid by ≥ 10 pixels of 64; the bound is 1.5 pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

constexpr int kSize = 64;
const glm::dvec3 kBlob(0.5, 0.3, 0.4);

// The centroid of the pixels brighter than a quarter of the brightest (x right, y down).
glm::dvec2 centroid(const Image& im) {
    float peak = 0.0f;
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x) peak = std::max(peak, im.at(x, y).r);
    glm::dvec2 sum(0.0);
    double weight = 0.0;
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x) {
            const double v = im.at(x, y).r;
            if (v < 0.25 * peak) continue;
            sum += v * glm::dvec2(x, y);
            weight += v;
        }
    EXPECT_GT(weight, 0.0) << "nothing drawn";
    return weight > 0.0 ? sum / weight : glm::dvec2(-1.0);
}

// Pixel (x right, y down) of a point at screen coordinates (sx, sy) in [−1, 1] (orthographic,
// parallel scale 1, square image): the centre of pixel i is at (i + ½)/N·2 − 1.
glm::dvec2 pixelOf(double sx, double sy) {
    return {(sx + 1.0) / 2.0 * kSize - 0.5, (1.0 - sy) / 2.0 * kSize - 0.5};
}

// The blob at kBlob in a 33³ volume over [−1, 1]³ (dir/blob.nii) and a white transfer function
// opaque above 0.5 (dir/white.json).
void writeBlob(const std::string& dir) {
    VolumeInfo info;
    info.dims = glm::ivec3(33);
    info.origin = glm::dvec3(-1.0);
    info.spacing = glm::dvec3(2.0 / 32);
    VolumeRegion data;
    data.box = info.indexBox();
    for (int z = 0; z < 33; ++z)
        for (int y = 0; y < 33; ++y)
            for (int x = 0; x < 33; ++x) {
                const glm::dvec3 d = info.worldFromIndex({x, y, z}) - kBlob;
                data.values.push_back(static_cast<float>(std::exp(-glm::dot(d, d) / (2 * 0.01))));
            }
    writeNifti(dir + "/blob.nii", info, data);
    writeText(
        dir + "/white.json",
        R"([{"RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1], "Points": [0.1, 0, 0.5, 0, 0.5, 1, 0.5, 0]}])");
}

TEST(GoldenOrientation, PngPixelsFollowTheHandProjectionAndTheOrbitTurnsRightHanded) {
    const std::string dir = freshDir("orientation");
    writeBlob(dir);
    const RunResult r =
        runKdswap(2,
                  "render --volume " + dir + "/blob.nii --tf " + dir +
                      "/white.json --size 64x64 --parallel-scale 1 --camera-position 0,0,5"
                      " --camera-focal-point 0,0,0 --camera-view-up 0,1,0 --frames 2 --orbit 180"
                      " --quiet --out " +
                      dir + "/o.png",
                  120);
    ASSERT_EQ(r.status, 0) << r.output;
    // Frame 0: screen x = world x, screen y = world y.
    const glm::dvec2 c0 = centroid(readImage(dir + "/o_0000.png"));
    const glm::dvec2 want0 = pixelOf(kBlob.x, kBlob.y);
    EXPECT_NEAR(c0.x, want0.x, 1.5) << "frame 0 centroid " << c0.x << "," << c0.y;
    EXPECT_NEAR(c0.y, want0.y, 1.5) << "frame 0 centroid " << c0.x << "," << c0.y;
    // Frame 1, azimuth +90° about +y: the eye at +x, right = forward × up = −z.
    const glm::dvec2 c1 = centroid(readImage(dir + "/o_0001.png"));
    const glm::dvec2 want1 = pixelOf(-kBlob.z, kBlob.y);
    EXPECT_NEAR(c1.x, want1.x, 1.5) << "frame 1 centroid " << c1.x << "," << c1.y;
    EXPECT_NEAR(c1.y, want1.y, 1.5) << "frame 1 centroid " << c1.x << "," << c1.y;
}

// Perspective on a non-square image: 96×64, the eye at (0, 0, 5) looking at the origin, view
// up +y, vertical view angle 30°. By hand: a point at depth d = 5 − z in front of the eye lands
// at screen y = (y / d) / tan 15° and x = (x / d) / (tan 15° · W/H), in [−1, 1] across each axis.
// The blob lands at pixel (60.5, 23.7); an aspect applied the wrong way or not at all, a
// horizontal view angle, or a square viewport stretched over the image moves it by ≥ 3.9 pixels;
// the bound is 1.5. After a +90° azimuth (the eye at +x) its screen x is −z at depth 5 − x.
TEST(GoldenOrientation, PerspectiveOnANonSquareImageFollowsTheHandProjection) {
    const std::string dir = freshDir("orientation_perspective");
    writeBlob(dir);
    constexpr int kWidth = 96, kHeight = 64;
    const RunResult r =
        runKdswap(3,
                  "render --volume " + dir + "/blob.nii --tf " + dir +
                      "/white.json --size 96x64 --view-angle 30 --camera-position 0,0,5"
                      " --camera-focal-point 0,0,0 --camera-view-up 0,1,0 --frames 2 --orbit 180"
                      " --quiet --out " +
                      dir + "/p.png",
                  120);
    ASSERT_EQ(r.status, 0) << r.output;
    const double t = std::tan(15.0 * M_PI / 180.0), aspect = double(kWidth) / kHeight;
    const auto pixelAt = [&](double x, double y, double depth) {
        const double sx = x / depth / (t * aspect), sy = y / depth / t;
        return glm::dvec2((sx + 1.0) / 2.0 * kWidth - 0.5, (1.0 - sy) / 2.0 * kHeight - 0.5);
    };
    const Image f0 = readImage(dir + "/p_0000.png");
    ASSERT_EQ(f0.width(), kWidth);
    ASSERT_EQ(f0.height(), kHeight);
    const glm::dvec2 c0 = centroid(f0), want0 = pixelAt(kBlob.x, kBlob.y, 5.0 - kBlob.z);
    EXPECT_NEAR(c0.x, want0.x, 1.5) << "frame 0 centroid " << c0.x << "," << c0.y;
    EXPECT_NEAR(c0.y, want0.y, 1.5) << "frame 0 centroid " << c0.x << "," << c0.y;
    const glm::dvec2 c1 = centroid(readImage(dir + "/p_0001.png"));
    const glm::dvec2 want1 = pixelAt(-kBlob.z, kBlob.y, 5.0 - kBlob.x);
    EXPECT_NEAR(c1.x, want1.x, 1.5) << "frame 1 centroid " << c1.x << "," << c1.y;
    EXPECT_NEAR(c1.y, want1.y, 1.5) << "frame 1 centroid " << c1.x << "," << c1.y;
}

}  // namespace
}  // namespace kdswap::test
