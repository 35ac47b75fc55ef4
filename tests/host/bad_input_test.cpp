// Bad input: every case gets one error line naming the file or flag, exit code 1 from every
// rank within 30 s (no rank left blocked in a collective), and no output file. Also a failure
// inside the frame loop on one render rank, which must end every rank the same way.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "src/io/volume_io.h"
#include "src/log.h"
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

// Runs `render ARGS` (which name the output) and checks the failure contract: exit code 1 from
// every rank within 30 s, one error line holding `needle`, nothing written under `dir` (its
// listing as it was before the run).
void expectFailureAt(const std::string& dir, const std::string& name, const std::string& args,
                     const std::string& needle) {
    const std::vector<std::string> before = listDir(dir);
    const RunResult r = runKdswap(kRanks, "render " + args, 30);
    SCOPED_TRACE(name + ": " + r.output);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.status, 124) << "timed out: a rank is blocked";
    for (int rank = 0; rank < kRanks; ++rank)
        EXPECT_EQ(r.rankCodes[rank], 1) << "rank " << rank << " (-1: it never reported)";
    EXPECT_LT(r.seconds, 30.0);
    EXPECT_NE(r.output.find("error: "), std::string::npos);
    EXPECT_NE(r.output.find(needle), std::string::npos)
        << "expected the message to name '" << needle << "'";
    // One error line: the host reports once.
    EXPECT_EQ(occurrences(r.output, "error: "), 1u);
    EXPECT_EQ(listDir(dir), before) << "an output file was left behind";
}

// The same with an output path in a fresh folder of its own.
void expectFailure(const std::string& name, const std::string& args, const std::string& needle) {
    const std::string dir = freshDir("bad_" + name);
    expectFailureAt(dir, name, args + " --out " + dir + "/out.png", needle);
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

// HDF5: a chunk whose deflate stream is damaged fails the render rank that reads it, at the
// load; a dataset that is not in the file fails on the host, naming those that are.
TEST_F(BadInput, CorruptHdf5Chunk) {
    const std::string p = path("chunks.h5");
    Hdf5WriteOptions options;
    options.chunk = glm::ivec3(16);
    options.deflate = 6;
    writeHdf5(p, rampInfo({40, 40, 40}), rampRegion({40, 40, 40}), options);
    std::ifstream in(p, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t zlib = bytes.rfind("\x78\x9c");  // the last chunk's zlib header
    ASSERT_NE(zlib, std::string::npos);
    for (std::size_t i = zlib + 2; i < zlib + 14 && i < bytes.size(); ++i) bytes[i] ^= 0x5a;
    std::ofstream(p, std::ios::binary) << bytes;
    expectFailure("hdf5_chunk", "--volume " + p, "chunks.h5:/volume: slices");
}

TEST_F(BadInput, Hdf5DatasetMissing) {
    const std::string p = path("one.h5");
    writeHdf5(p, rampInfo({8, 8, 8}), rampRegion({8, 8, 8}), Hdf5WriteOptions{});
    expectFailure("hdf5_missing_dataset", "--volume " + p + ":/nope",
                  "one.h5:/nope: no such dataset (/nope does not exist; datasets: /volume)");
}

// A file on which libhdf5 itself crashes (tests/data/hdf5/crashes_libhdf5.h5): the host's
// open and every render rank's meet it in a child process, so the job ends as for any bad
// file, not with a rank's SIGSEGV.
TEST_F(BadInput, Hdf5ThatCrashesTheLibrary) {
    expectFailure(
        "hdf5_crash",
        "--volume " + std::string(KDSWAP_SOURCE_DIR) + "/tests/data/hdf5/crashes_libhdf5.h5",
        "crashes_libhdf5.h5: libhdf5 crashed reading the file's metadata (");
}

// ---- Memory and input guards ----

// A detached gzip NRRD whose header claims `claimed` voxels (uint8) for the gzip stream of
// `stored` zero voxels.
void writeGzipNrrd(const std::string& header, glm::ivec3 claimed, glm::ivec3 stored) {
    VolumeInfo info = rampInfo(stored);
    VolumeRegion zeros;
    zeros.box = {glm::ivec3(0), stored};
    zeros.values.assign(static_cast<std::size_t>(zeros.box.voxelCount()), 0.0f);
    writeNrrd(header, info, zeros, true);  // header.nhdr + its gzip data file
    std::ifstream in(header);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = text.find("sizes: ");
    ASSERT_NE(at, std::string::npos) << text;
    const std::size_t end = text.find('\n', at);
    text.replace(at, end - at, fmt("sizes: ", claimed.x, " ", claimed.y, " ", claimed.z));
    std::ofstream(header) << text;
}

TEST_F(BadInput, GzipBombStopsAtTheClaimedSize) {
    // 16 MiB of zeros (~16 KiB of gzip) behind a header that claims 512 bytes: decoding stops
    // one byte past the claim.
    writeGzipNrrd(path("bomb.nhdr"), {8, 8, 8}, {256, 256, 256});
    expectFailure("gzip_bomb", "--volume " + path("bomb.nhdr"),
                  "holds more than the 512 bytes of voxel data the header expects");
}

TEST_F(BadInput, GzipHeaderClaimingMoreThanDeflateCanHoldIsRefusedBeforeAllocating) {
    // 1000³ bytes claimed from a stream of ~100 bytes: refused before the 1 GB buffer exists.
    writeGzipNrrd(path("claim.nhdr"), {1000, 1000, 1000}, {8, 8, 8});
    expectFailure("gzip_claim", "--volume " + path("claim.nhdr") + " --max-memory 64G",
                  "the header claims 1000000000 bytes of voxel data, more than a gzip stream of");
}

TEST_F(BadInput, MaxMemory) {
    // 256³ texels alone take 256 MiB (resampled floats, the GL copy, the gradient texture).
    expectFailure("max_memory", "--volume sphere:64 --max-memory 1M",
                  "MiB for a render rank's brick, more than the limit of 1.0 MiB per rank "
                  "(--max-memory)");
    expectFailure("max_memory_value", "--volume sphere:16 --max-memory lots",
                  "--max-memory 'lots': expected a size such as 4G, 512M or 1048576");
}

// An output that would overwrite an input (the same file, under any name) is refused, and the
// input is left as it was.
TEST_F(BadInput, OutputThatIsAnInput) {
    const std::string raw = path("volume.png");  // a raw volume that happens to end in .png
    writeText(raw, std::string(1000, 'x'));
    const auto expectRefused = [&](const std::string& name, const std::string& args,
                                   const std::string& needle, const std::string& input,
                                   const std::string& before) {
        expectFailureAt(dir_, name, args, needle);
        std::ifstream in(input);
        const std::string after((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
        EXPECT_EQ(after, before) << "the input was changed";
    };
    expectRefused(
        "out_is_volume", "--volume " + raw + " --raw-dims 10,10,10 --out " + raw,
        "--out " + raw + ": is an input volume '" + raw + "'; refusing to overwrite an input", raw,
        std::string(1000, 'x'));
    ASSERT_EQ(::symlink(raw.c_str(), path("link.png").c_str()), 0);
    expectRefused("out_links_to_volume",
                  "--volume " + raw + " --raw-dims 10,10,10 --out " + path("link.png"),
                  "is an input volume", raw, std::string(1000, 'x'));
    const std::string scene = "{\"volume\": \"sphere:16\"}";
    writeText(path("scene.json"), scene);
    expectRefused("stats_is_scene",
                  "--scene " + path("scene.json") + " --out " + path("out.png") + " --stats " +
                      path("scene.json"),
                  "--stats " + path("scene.json") + ": is the scene file", path("scene.json"),
                  scene);
}

// Two outputs of one run naming the same file (the statistics over a frame), under its own
// name, a frame of a sequence, or a link to a file not made yet: refused, nothing written.
TEST_F(BadInput, TwoOutputsNameTheSameFile) {
    const std::string out = path("same.png");
    expectFailureAt(dir_, "stats_is_out", "--volume sphere:16 --out " + out + " --stats " + out,
                    "--stats " + out + ": is also the image output '" + out + "' (--out)");
    expectFailureAt(dir_, "stats_is_a_frame",
                    "--volume sphere:16 --frames 3 --out " + path("seq.png") + " --stats " +
                        path("seq_0002.png"),
                    "is also the image output '" + path("seq_0002.png") + "'");
    ASSERT_EQ(::symlink("same.png", path("link.json").c_str()), 0);
    expectFailureAt(dir_, "stats_links_to_out",
                    "--volume sphere:16 --out " + out + " --stats " + path("link.json"),
                    "two outputs of one run cannot name the same file");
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
    expectFailure("malformed_scene", "--scene " + path("scene.json"),
                  "scene.json: malformed JSON: parse error at line 1");
    writeText(path("array.json"), "[1, 2]");
    expectFailure("scene_not_object", "--scene " + path("array.json"),
                  "array.json: expected a scene object");
}

// A number beyond double's range makes nlohmann throw out_of_range, not parse_error: it used
// to escape and abort the host (exit 134).
TEST_F(BadInput, JsonNumberOverflow) {
    writeText(path("big.json"),
              "{\"volume\": \"sphere:16\", \"render\": {\"sample_distance\": 1e400}}");
    expectFailure("scene_overflow", "--scene " + path("big.json"),
                  "big.json: malformed JSON: number overflow parsing '1e400'");
    writeText(path("bigtf.json"), "[{\"RGBPoints\": [0, 0, 0, 1e400, 1, 1, 1, 1]}]");
    expectFailure("tf_overflow", "--volume sphere:16 --tf " + path("bigtf.json"),
                  "bigtf.json: malformed JSON: number overflow");
    writeText(path("biggo.json"), "{\"Points\": [0, 0, 0.5, 0, -1e999, 1, 0.5, 0]}");
    expectFailure("go_overflow",
                  "--volume sphere:16 --shading phong --gradient-opacity " + path("biggo.json"),
                  "biggo.json: malformed JSON: number overflow");
}

TEST_F(BadInput, UnknownSceneField) {
    writeText(path("scene.json"), "{\"volume\": \"sphere:16\", \"camra\": {}}");
    expectFailure("unknown_field", "--scene " + path("scene.json"), "camra");
}

TEST_F(BadInput, TransferFunctionUnsorted) {
    writeText(path("tf.json"),
              "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1], \"Points\": [0.5, 0, 0.5, 0, "
              "0.2, 1, 0.5, 0]}]");
    expectFailure("tf_unsorted", "--volume sphere:16 --tf " + path("tf.json"),
                  "tf.json: Points point 1: x = 0.2 is below the previous point's x = 0.5");
}

TEST_F(BadInput, TransferFunctionOutOfRange) {
    writeText(path("tf.json"), "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1.5, 1, 1]}]");
    expectFailure("tf_range", "--volume sphere:16 --tf " + path("tf.json"),
                  "tf.json: RGBPoints point 1: r = 1.5 outside [0, 1]");
    writeText(path("tf2.json"),
              "[{\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1], \"Points\": "
              "[0, 0, 0.5, 0, 1, 2, 0.5, 0]}]");
    expectFailure("tf_opacity_range", "--volume sphere:16 --tf " + path("tf2.json"),
                  "tf2.json: Points point 1: opacity = 2 outside [0, 1]");
}

TEST_F(BadInput, MalformedTransferFunctionJson) {
    writeText(path("tf.json"), "[{\"RGBPoints\": [0, 0, 0, ");
    expectFailure("tf_malformed", "--volume sphere:16 --tf " + path("tf.json"),
                  "tf.json: malformed JSON: parse error");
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
    expectFailureAt(dir, "out_folder", "--volume sphere:16 --out " + dir + "/missing/out.png",
                    "folder '" + dir + "/missing' does not exist or is not writable");
}

// ---- Methods and styles: each rejected with one line naming the flag or field ----

TEST_F(BadInput, MethodAndStyleNames) {
    expectFailure("method", "--volume sphere:16 --method bogus", "--method 'bogus'");
    expectFailure("classification", "--volume sphere:16 --classification x",
                  "--classification 'x'");
    expectFailure("projection", "--volume sphere:16 --projection x", "--projection 'x'");
    expectFailure("shading", "--volume sphere:16 --shading x", "--shading 'x'");
}

TEST_F(BadInput, Isosurfaces) {
    expectFailure("iso_count", "--volume sphere:16 --iso 1 --iso 2 --iso 3 --iso 4 --iso 5",
                  "--iso: 5 isosurfaces");
    expectFailure("iso_bad", "--volume sphere:16 --iso bad", "--iso 'bad'");
    expectFailure("iso_mip", "--volume sphere:16 --iso 0.5 --projection mip",
                  "isosurfaces (--iso, volume.style.isosurfaces) need the composite projection");
}

TEST_F(BadInput, Clipping) {
    expectFailure("clip_normal", "--volume sphere:16 --clip-plane 0,0,0,0,0,0",
                  "--clip-plane '0,0,0,0,0,0': the normal is zero");
    expectFailure("clip_box", "--volume sphere:16 --clip-box 2,0,0,1,1,1", "--clip-box '2,0,0");
}

TEST_F(BadInput, StyleRanges) {
    expectFailure("early_zero", "--volume sphere:16 --early-termination 0",
                  "--early-termination 0");
    expectFailure("early_big", "--volume sphere:16 --early-termination 1.5",
                  "--early-termination 1.5");
    expectFailure("lighting", "--volume sphere:16 --lighting 0.2,0.7,0.3", "--lighting '0.2");
    expectFailure("sil_threshold", "--volume sphere:16 --silhouette-threshold 0",
                  "--silhouette-threshold 0");
    expectFailure("cue_strength", "--volume sphere:16 --depth-cue-strength 2",
                  "--depth-cue-strength 2");
}

// Gradient-opacity files are read once the transfer function's range is known, after the
// bricks are loaded: the failure comes later than the others, and must end every rank all
// the same.
TEST_F(BadInput, GradientOpacityFiles) {
    expectFailure("go_missing", "--volume sphere:16 --gradient-opacity " + path("missing.json"),
                  "missing.json");
    writeText(path("go.json"), "{\"Points\": [0, 0, 0.5, ");
    expectFailure("go_malformed", "--volume sphere:16 --gradient-opacity " + path("go.json"),
                  "go.json: malformed JSON");
}

TEST_F(BadInput, SceneStyleFieldOfTheWrongType) {
    writeText(path("scene.json"),
              "{\"volume\": {\"path\": \"sphere:16\", \"style\": {\"shading\": 3}}}");
    expectFailure("scene_style", "--scene " + path("scene.json"),
                  "scene.json: volume.style.shading: expected a string");
}

// ---- A failure inside the frame loop ----

// `--dump-images DIR` makes every render rank write DIR/rank_<r>.exr during the first frame;
// with DIR/rank_1.exr a folder, render rank 1 (world rank 2) fails there, after setup and the
// bricks agreed on success. Every rank must still end with 1, one error line naming the file,
// no image written for any frame, within the same bound as the input errors.
TEST_F(BadInput, FrameLoopFailureOnOneRenderRankEndsEveryRank) {
    const std::string dir = freshDir("bad_frame_loop");
    const auto run = [&](const std::string& name, bool block) {
        const std::string out = dir + "/" + name + "_out", dump = dir + "/" + name + "_dump";
        EXPECT_EQ(::mkdir(out.c_str(), 0755), 0);
        EXPECT_EQ(::mkdir(dump.c_str(), 0755), 0);
        if (block) {
            EXPECT_EQ(::mkdir((dump + "/rank_1.exr").c_str(), 0755), 0);
        }
        return runKdswap(kRanks,
                         "render --volume sphere:24 --size 64x48 --frames 2 --dump-images " + dump +
                             " --out " + out + "/o.png",
                         30);
    };
    const std::string out = dir + "/blocked_out", dump = dir + "/blocked_dump";

    // The control: the same run with nothing in the way succeeds and writes both dumps, so
    // the failure below is the blocked write and nothing else.
    const RunResult ok = run("control", false);
    ASSERT_EQ(ok.status, 0) << ok.output;
    EXPECT_TRUE(fileExists(dir + "/control_dump/rank_0.exr"));
    EXPECT_TRUE(fileExists(dir + "/control_dump/rank_1.exr"));
    EXPECT_TRUE(fileExists(dir + "/control_out/o_0001.png"));

    const RunResult r = run("blocked", true);
    SCOPED_TRACE(r.output);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.status, 124) << "timed out: a rank is blocked";
    for (int rank = 0; rank < kRanks; ++rank)
        EXPECT_EQ(r.rankCodes[rank], 1) << "rank " << rank << " (-1: it never reported)";
    EXPECT_LT(r.seconds, 30.0);
    std::size_t lines = 0, at = std::string::npos;
    for (std::size_t p = r.output.find("error: "); p != std::string::npos;
         p = r.output.find("error: ", p + 1))
        ++lines, at = p;
    ASSERT_EQ(lines, 1u);
    const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_NE(line.find("rank_1.exr"), std::string::npos) << line;
    // The error line carries the rank that failed (world rank 2), not the host's.
    EXPECT_NE(r.output.find("kdswap[2] error: "), std::string::npos);
    EXPECT_TRUE(listDir(out).empty()) << "an output image was written";
    // Render rank 0 wrote its dump; rank 1 left no temporary file behind.
    for (const std::string& name : listDir(dump))
        EXPECT_TRUE(name == "rank_0.exr" || name == "rank_0.json" || name == "rank_1.exr")
            << "left behind: " << name;
}

// Several volumes: each mistake one line naming the volume and what was expected.
TEST_F(BadInput, SeveralVolumes) {
    // Two generated volumes live in [−1, 1]³; a transform moves the second far away.
    writeText(path("apart.json"),
              R"({"volumes": [{"path": "sphere:16"}, {"path": "sphere:16", "transform":
              [[1, 0, 0, 100], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}]})");
    expectFailure("apart", "--scene " + path("apart.json"), "does not overlap volume 1's");
    writeText(path("singular.json"),
              R"({"volumes": [{"path": "sphere:16"}, {"path": "sphere:16", "transform":
              [[1, 0, 0, 0], [2, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}]})");
    expectFailure("singular", "--scene " + path("singular.json"), "transform: index axis 1");
    writeText(path("affine.json"),
              R"({"volume": {"path": "sphere:16", "transform":
              [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}})");
    expectFailure("affine", "--scene " + path("affine.json"), "last row 0 0 0 1");
    expectFailure("weight_mode", "--volume sphere:16 --volume sphere:16 --weight-by 1:w.json",
                  "--weight-by needs --fusion weight");
    expectFailure("weight_self",
                  "--volume sphere:16 --volume sphere:16 --weight-by 2:w.json --fusion weight",
                  "--weight-by 2: expected another volume's number, 1 to 2");
    expectFailure("channels",
                  "--volume sphere:8 --volume sphere:8 --volume sphere:8 --volume sphere:8 "
                  "--fusion channels",
                  "--fusion channels: 4 volumes; expected at most 3");
    expectFailure("five",
                  "--volume sphere:8 --volume sphere:8 --volume sphere:8 --volume sphere:8 "
                  "--volume sphere:8",
                  "--volume: 5 volumes; expected at most 4");
    expectFailure("control_spec", "--volume sphere:8 --control tcp:80",
                  "--control 'tcp:80': expected 'stdin' or 'unix:PATH'");
    expectFailure(
        "control_exists",
        "--volume sphere:8 --control unix:" + std::string(KDSWAP_SOURCE_DIR) + "/README.md",
        "README.md exists; expected a path for a new socket");
    expectFailure("fusion_name", "--volume sphere:8 --volume sphere:8 --fusion blend",
                  "--fusion 'blend': expected 'alternate', 'intermix', 'weight', 'channels' or "
                  "'priority'");
    expectFailure("pre", "--volume sphere:8 --volume sphere:8 --classification pre",
                  "--classification pre: several volumes are fused");
    expectFailure("pre_label", "--volume sphere:8 --label --classification pre",
                  "--classification pre: a label map is classified per sample");
    expectFailure("mip_four",
                  "--volume sphere:8 --projection mip --volume sphere:8 --projection mip "
                  "--volume sphere:8 --projection mip --volume sphere:8 --projection mip",
                  "projection mip: at most 3 volumes are fused into one projection");
    expectFailure("label_iso", "--volume sphere:8 --volume sphere:8 --label --iso 1",
                  "volume 2: isosurfaces (--iso) of a label map (--label)");
    expectFailure("mip", "--volume sphere:8 --volume sphere:8 --projection mip",
                  "volume 2: projection mip but volume 1's is composite: fused volumes are "
                  "projected together");
    writeText(path("labels.txt"), "1 one 255 0 0 0\n1 again 0 255 0 0\n");
    expectFailure("label_twice",
                  "--volume sphere:8 --volume sphere:8 --label --label-table " + path("labels.txt"),
                  "labels.txt: line 2: label 1 is listed twice");
    writeText(path("labels_bad.txt"), "3 three 300 0 0 0\n");
    expectFailure("label_colour",
                  "--volume sphere:8 --label --label-table " + path("labels_bad.txt"),
                  "labels_bad.txt: line 1: colour 300: expected 0 to 255");
}

// A label table that misses labels of the volume: one warning naming them, and the render
// goes on with generated colours for them.
TEST_F(BadInput, LabelTableMissingLabelsWarnsAndRenders) {
    // sphere:16 as labels: values 0..1 round to labels 0 and 1; the table lists only 2.
    writeText(path("only2.txt"), "2 two 0 255 0 0\n");
    const std::string dir = freshDir("bad_label_missing");
    const RunResult r = runKdswap(kRanks,
                                  "render --volume sphere:16 --label --label-table " +
                                      path("only2.txt") + " --quiet --out " + dir + "/o.png",
                                  60);
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("warning: " + path("only2.txt") +
                            ": 1 label value of sphere:16 not in "
                            "the table (1): drawn in generated colours"),
              std::string::npos)
        << r.output;
    EXPECT_TRUE(fileExists(dir + "/o.png"));
}

// Time series: a pattern that matches nothing, steps of different dims, a step beyond the
// series, temporal enhancement of a single volume.
TEST_F(BadInput, TimeSeries) {
    expectFailure("pattern_none", "--volume " + path("none_%03d.nii"),
                  "the series pattern matches no file");
    expectFailure("pattern_two", "--volume " + path("t_%d_%d.nii"),
                  "a series pattern takes exactly one integer conversion");
    for (int s = 0; s < 2; ++s) {
        VolumeInfo info;
        info.dims = s == 0 ? glm::ivec3(8) : glm::ivec3(8, 8, 9);
        VolumeRegion data;
        data.box = info.indexBox();
        data.values.assign(static_cast<std::size_t>(info.voxelCount()), 1.0f);
        writeNifti(path(fmt("dims_", s, ".nii")), info, data);
        info.dims = glm::ivec3(8);
        data.box = info.indexBox();
        data.values.assign(static_cast<std::size_t>(info.voxelCount()), 1.0f);
        writeNifti(path(fmt("ok_", s, ".nii")), info, data);
    }
    expectFailure("step_dims", "--volume " + path("dims_%d.nii") + " --frames 2 --time-per-frame 1",
                  "dims_1.nii: step 1 has dims 8x8x9, the first step");
    expectFailure("time_beyond", "--volume " + path("ok_%d.nii") + " --time 5",
                  "--time 5: the volume has 2 time steps, expected 0 to 1");
    expectFailure("temporal_single", "--volume sphere:8 --temporal",
                  "temporal enhancement (--temporal) needs a time series");
}

}  // namespace
}  // namespace kdswap::test
