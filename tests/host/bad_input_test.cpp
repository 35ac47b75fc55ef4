// Bad input: every case gets one error line naming the file or flag, a non-zero exit from
// every rank within 30 s (no rank left blocked in a collective), and no output file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "src/volume_io.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

constexpr int kRanks = 3;  // a host and two render ranks

VolumeRegion rampRegion(glm::ivec3 dims) {
    VolumeRegion r;
    r.box = {glm::ivec3(0), dims};
    r.values.resize(static_cast<std::size_t>(r.box.voxelCount()));
    for (std::size_t i = 0; i < r.values.size(); ++i) r.values[i] = static_cast<float>(i % 251);
    return r;
}

VolumeInfo rampInfo(glm::ivec3 dims) {
    VolumeInfo info;
    info.dims = dims;
    info.type = ScalarType::U8;
    return info;
}

void truncateFile(const std::string& path, long keep) {
    ASSERT_EQ(::truncate(path.c_str(), keep), 0) << path;
}

// Runs `args` (plus an output path) and checks the failure contract.
void expectFailure(const std::string& name, const std::string& args, const std::string& needle) {
    const std::string dir = freshDir("bad_" + name);
    const std::string out = dir + "/out.png";
    const RunResult r = runKdswap(kRanks, "render " + args + " --out " + out, 30);
    SCOPED_TRACE(name + ": " + r.output);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.status, 124) << "timed out: a rank is blocked";
    for (int rank = 0; rank < kRanks; ++rank)
        EXPECT_NE(r.rankCodes[rank], 0) << "rank " << rank << " exited with success";
    EXPECT_LT(r.seconds, 30.0);
    EXPECT_NE(r.output.find("error: "), std::string::npos);
    EXPECT_NE(r.output.find(needle), std::string::npos)
        << "expected the message to name '" << needle << "'";
    // One error line: the host reports once.
    std::size_t lines = 0;
    for (std::size_t p = r.output.find("error: "); p != std::string::npos;
         p = r.output.find("error: ", p + 1))
        ++lines;
    EXPECT_EQ(lines, 1u);
    EXPECT_TRUE(listDir(dir).empty()) << "an output file was left behind";
}

class BadInput : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = freshDir("bad_inputs"); }
    std::string path(const std::string& name) const { return dir_ + "/" + name; }
    std::string dir_;
};

TEST_F(BadInput, MissingFile) {
    expectFailure("missing", "--volume " + path("nope.nii"), "nope.nii");
}

TEST_F(BadInput, UnreadableFile) {
    // A folder where a file is expected cannot be read, even by root.
    const std::string p = path("folder.nii");
    ASSERT_EQ(::mkdir(p.c_str(), 0755), 0);
    expectFailure("unreadable", "--volume " + p, "folder.nii");
}

TEST_F(BadInput, UnknownFormat) {
    writeText(path("volume.xyz"), "hello");
    expectFailure("unknown_format", "--volume " + path("volume.xyz"), "volume.xyz");
}

TEST_F(BadInput, TruncatedNifti) {
    const std::string p = path("short.nii");
    writeNifti(p, rampInfo({20, 20, 20}), rampRegion({20, 20, 20}));
    truncateFile(p, 352 + 20 * 20 * 10);
    expectFailure("truncated_nifti", "--volume " + p, "short.nii");
}

TEST_F(BadInput, TruncatedCompressedNifti) {
    const std::string p = path("short.nii.gz");
    writeNifti(p, rampInfo({40, 40, 40}), rampRegion({40, 40, 40}));
    std::ifstream in(p, std::ios::binary | std::ios::ate);
    const long size = static_cast<long>(in.tellg());
    truncateFile(p, size / 2);
    expectFailure("truncated_gz", "--volume " + p, "short.nii.gz");
}

TEST_F(BadInput, NrrdSizesDisagreeWithData) {
    writeText(path("bad.nhdr"),
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n"
              "data file: bad.raw\n\n");
    writeText(path("bad.raw"), std::string(500, 'x'));
    expectFailure("nrrd_sizes", "--volume " + path("bad.nhdr"), "bad");
}

TEST_F(BadInput, RawDimsDisagreeWithFile) {
    writeText(path("small.raw"), std::string(1000, 'x'));
    expectFailure("raw_sizes", "--volume " + path("small.raw") + " --raw-dims 10,10,11",
                  "small.raw");
}

TEST_F(BadInput, ZeroNegativeAndAbsurdDims) {
    writeText(path("v.raw"), std::string(1000, 'x'));
    expectFailure("zero_dims", "--volume " + path("v.raw") + " --raw-dims 0,10,10", "dims");
    expectFailure("negative_dims", "--volume " + path("v.raw") + " --raw-dims 10,-10,10", "dims");
    writeText(path("neg.nhdr"),
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 -5 10\n"
              "encoding: raw\ndata file: v.raw\n\n");
    expectFailure("negative_nrrd", "--volume " + path("neg.nhdr"), "neg.nhdr");
    expectFailure("absurd_dims", "--volume " + path("v.raw") + " --raw-dims 100000,100000,100000",
                  "dims");
}

TEST_F(BadInput, UnknownType) {
    writeText(path("v.raw"), std::string(1000, 'x'));
    expectFailure("unknown_type",
                  "--volume " + path("v.raw") + " --raw-dims 10,10,10 --raw-type u7", "--raw-type");
    writeText(path("t.nhdr"),
              "NRRD0004\ntype: complex\ndimension: 3\nsizes: 10 10 10\n"
              "encoding: raw\ndata file: v.raw\n\n");
    expectFailure("unknown_nrrd_type", "--volume " + path("t.nhdr"), "t.nhdr");
}

TEST_F(BadInput, MalformedSceneJson) {
    writeText(path("scene.json"), "{\"volume\": \"sphere:16\", \"camera\": {");
    expectFailure("malformed_scene", "--scene " + path("scene.json"), "scene.json");
}

TEST_F(BadInput, UnknownSceneField) {
    writeText(path("scene.json"), "{\"volume\": \"sphere:16\", \"camra\": {}}");
    expectFailure("unknown_field", "--scene " + path("scene.json"), "camra");
}

TEST_F(BadInput, TransferFunctionUnsorted) {
    writeText(path("tf.json"),
              "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1], \"Points\": [0.5, 0, 0.5, 0, "
              "0.2, 1, 0.5, 0]}]");
    expectFailure("tf_unsorted", "--volume sphere:16 --tf " + path("tf.json"), "tf.json");
}

TEST_F(BadInput, TransferFunctionOutOfRange) {
    writeText(path("tf.json"), "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1.5, 1, 1]}]");
    expectFailure("tf_range", "--volume sphere:16 --tf " + path("tf.json"), "tf.json");
    writeText(path("tf2.json"),
              "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1], \"Points\": "
              "[0, 0, 0.5, 0, 1, 2, 0.5, 0]}]");
    expectFailure("tf_opacity_range", "--volume sphere:16 --tf " + path("tf2.json"), "tf2.json");
}

TEST_F(BadInput, MalformedTransferFunctionJson) {
    writeText(path("tf.json"), "[{\"RGBPoints\": [0, 0, 0, ");
    expectFailure("tf_malformed", "--volume sphere:16 --tf " + path("tf.json"), "tf.json");
}

TEST_F(BadInput, ViewUpParallelToViewDirection) {
    expectFailure("view_up",
                  "--volume sphere:16 --camera-position 0,0,10 "
                  "--camera-focal-point 0,0,0 --camera-view-up 0,0,1",
                  "view_up");
}

TEST_F(BadInput, ImageSize) {
    expectFailure("size_zero", "--volume sphere:16 --size 0x100", "--size");
    expectFailure("size_huge", "--volume sphere:16 --size 20000x100", "--size");
}

TEST_F(BadInput, BrickResZero) {
    expectFailure("brick_res", "--volume sphere:16 --brick-res 0", "--brick-res");
}

TEST_F(BadInput, BadGeneratorSpec) {
    expectFailure("generator", "--volume sphere:abc", "sphere:abc");
}

// NaN/Inf voxels are not an error: they render transparent, with one warning for the run.
TEST_F(BadInput, NonFiniteVoxelsWarnOnceAndRender) {
    VolumeInfo info;
    info.dims = {16, 12, 10};
    info.type = ScalarType::F32;
    VolumeRegion data;
    data.box = info.indexBox();
    data.values.assign(static_cast<std::size_t>(data.box.voxelCount()), 0.5f);
    data.values[17] = std::numeric_limits<float>::quiet_NaN();
    data.values[900] = std::numeric_limits<float>::infinity();
    data.values[1500] = -std::numeric_limits<float>::infinity();
    const std::string volume = path("nan.nii");
    writeNifti(volume, info, data);
    const std::string out = path("nan.png");
    const RunResult r = runKdswap(kRanks, "render --volume " + volume + " --out " + out, 60);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fileExists(out));
    std::size_t warnings = 0;
    for (std::size_t p = r.output.find("warning: "); p != std::string::npos;
         p = r.output.find("warning: ", p + 1))
        ++warnings;
    EXPECT_EQ(warnings, 1u) << r.output;
    EXPECT_NE(r.output.find("3 non-finite voxels"), std::string::npos) << r.output;
}

TEST_F(BadInput, OutputFolderMissing) {
    const std::string dir = freshDir("bad_out_folder");
    const RunResult r =
        runKdswap(kRanks, "render --volume sphere:16 --out " + dir + "/missing/out.png", 30);
    EXPECT_NE(r.status, 0);
    for (int rank = 0; rank < kRanks; ++rank) EXPECT_NE(r.rankCodes[rank], 0);
    EXPECT_NE(r.output.find("missing"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace kdswap::test
