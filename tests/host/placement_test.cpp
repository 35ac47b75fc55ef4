// World placement, end to end: a field sampled on a rotated and mirrored grid (written as
// NIfTI with an sform, and with a qform) renders like the same field sampled on an
// axis-aligned grid, with the same camera, on 1 and 3 render ranks. The field is two Gaussian
// blobs of different heights placed off-centre, so a mirror ignored moves a blob by 16 voxels
// (measured 16 dB, max error 1.0), and half a voxel of offset along the file's first axis (a
// voxel-corner convention) gives 28 dB, max error 0.23. Both grids reconstruct the same smooth
// field by Catmull–Rom from different voxels: measured 76 dB, max error 0.003. Bounds: PSNR
// ≥ 50 dB and max error ≤ 0.02.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

const glm::dvec3 kCentre(20.0);

double blobs(glm::dvec3 w) {
    const auto blob = [&](glm::dvec3 c, double sigma) {
        const glm::dvec3 d = w - c;
        return std::exp(-glm::dot(d, d) / (2 * sigma * sigma));
    };
    return blob(kCentre + glm::dvec3(8, 0, 0), 4.0) +
           0.6 * blob(kCentre + glm::dvec3(0, 6, -4), 3.0);
}

void writeField(const std::string& path, const VolumeInfo& info, bool sform) {
    VolumeRegion data;
    data.box = info.indexBox();
    for (int z = 0; z < info.dims.z; ++z)
        for (int y = 0; y < info.dims.y; ++y)
            for (int x = 0; x < info.dims.x; ++x)
                data.values.push_back(static_cast<float>(blobs(info.worldFromIndex({x, y, z}))));
    NiftiWriteOptions options;
    options.useSform = sform;
    writeNifti(path, info, data, options);
}

Image renderTo(int np, const std::string& volume, const std::string& dir, const std::string& name) {
    const std::string tf = dir + "/tf.json";
    writeText(tf, R"([{"RGBPoints": [0, 0.1, 0.2, 1, 0.5, 1, 0.6, 0.1, 1, 1, 1, 1],)"
                  R"( "Points": [0.05, 0, 0.5, 0, 1, 0.9, 0.5, 0]}])");
    const std::string out = dir + "/" + name + ".exr";
    const RunResult r =
        runKdswap(np,
                  "render --volume " + volume + " --tf " + tf +
                      " --brick-res native --size 128x128 --camera-position 70,45,60"
                      " --camera-focal-point 20,20,20 --camera-view-up 0,0,1 --view-angle 30"
                      " --sample-distance 0.5 --opacity-unit-distance 1 --early-termination 1"
                      " --classification post --quiet --out " +
                      out,
                  300);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
    return fileExists(out) ? readImage(out) : Image();
}

TEST(GoldenPlacement, RotatedMirroredGridRendersLikeTheAxisAlignedOne) {
    const std::string dir = freshDir("placement");
    VolumeInfo aligned;
    aligned.dims = glm::ivec3(41);
    aligned.spacing = glm::dvec3(1.0);
    writeField(dir + "/aligned.nii", aligned, false);
    // Rz(35°)·Rx(20°) with x mirrored; voxel (30,30,30) at the centre, so the grid covers
    // the blobs with room to spare whichever way it turns.
    VolumeInfo rotated;
    rotated.dims = glm::ivec3(61);
    rotated.spacing = glm::dvec3(1.0);
    const double a = 35 * M_PI / 180, b = 20 * M_PI / 180;
    const glm::dmat3 rz(glm::dvec3(std::cos(a), std::sin(a), 0),
                        glm::dvec3(-std::sin(a), std::cos(a), 0), glm::dvec3(0, 0, 1));
    const glm::dmat3 rx(glm::dvec3(1, 0, 0), glm::dvec3(0, std::cos(b), std::sin(b)),
                        glm::dvec3(0, -std::sin(b), std::cos(b)));
    rotated.direction =
        rz * rx * glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    rotated.origin = kCentre - rotated.direction * glm::dvec3(30.0);
    writeField(dir + "/rotated_sform.nii", rotated, true);
    writeField(dir + "/rotated_qform.nii.gz", rotated, false);

    const Image want = renderTo(2, dir + "/aligned.nii", dir, "aligned");
    ASSERT_GT(want.width(), 0);
    double alpha = 0.0;
    for (int y = 0; y < want.height(); ++y)
        for (int x = 0; x < want.width(); ++x) alpha += want.at(x, y).a;
    ASSERT_GT(alpha / (128.0 * 128.0), 0.05) << "the blobs must cover part of the frame";
    for (const std::string file : {"rotated_sform.nii", "rotated_qform.nii.gz"})
        for (int np : {2, 4}) {
            const Image got = renderTo(np, dir + "/" + file, dir, fmt(file, "_np", np));
            ASSERT_EQ(got.width(), 128) << file;
            const double p = psnr(want, got), e = maxAbsDifference(want, got);
            std::printf("%s, %d render ranks: PSNR %.1f dB, max error %.4f\n", file.c_str(), np - 1,
                        p, e);
            EXPECT_GE(p, 50.0) << file << " np " << np;
            EXPECT_LE(e, 0.02) << file << " np " << np;
            if (p < 50.0 || e > 0.02)
                writeImage(fmt(dir, "/diff_", file, "_np", np, ".png"),
                           differenceImage(want, got, 10.0f));
        }
}

}  // namespace
}  // namespace kdswap::test
