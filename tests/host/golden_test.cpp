// Golden tests: the same scene rendered with 1, 2, 3, 4, 7 and 8 render ranks matches the
// single-process render. With --brick-res native every sample is the same trilinear value of
// the same voxels on every rank count, so only float rounding differs (measured: max channel
// error ≤ 6e-4, PSNR ≥ 105 dB — rounding that tips pre-integration's midpoint test in a few
// pixels; the slicer's images differed by 3e-5); these runs take every sample (--early-termination
// 1), since a brick cannot see that the bricks in front already made a pixel opaque. The bounds are
// set by what they must catch: a sample missed or drawn twice along a seam moves the pixels on it
// by one sample's opacity, ≥ 3e-3 here (tests/node cites the same), and a seam line of such pixels
// in a 160² image is ~72 dB — so max error ≤ 1e-3 and PSNR ≥ 90 dB. Resampled to 256³ each
// brick's grid differs with the decomposition, so samples differ by the resampler's
// reconstruction error (measured 47–54 dB, max 0.11): PSNR ≥ 40 dB and max ≤ 0.2, where a
// brick missing or drawn twice moves its pixels by its opacity (0.3–0.9 for this transfer
// function). Every style of both methods, with the default early termination at 0.99 (each
// brick stops on its own: up to 1% of a pixel behind an opaque brick), holds ≥ 45 dB against
// the 1-rank image at 3 and 8 render ranks.
// A failure writes the difference image next to the renders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

const char* kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";

// ch2 (mricron-data, which scripts/setup.sh installs); missing, the test fails rather than
// render something else.
std::string goldenVolume() {
    EXPECT_TRUE(fileExists(kCh2)) << kCh2 << " is missing: scripts/setup.sh installs mricron-data";
    return std::string(kCh2) + " --tf mri";
}

// Renders two frames of an orbit (the default camera, then 40° round) into `dir`.
std::vector<Image> render(int np, const std::string& args, const std::string& dir) {
    const std::string out = dir + "/np" + std::to_string(np) + ".exr";
    const RunResult r =
        runKdswap(np, "render " + args + " --frames 2 --orbit 80 --quiet --out " + out, 300);
    EXPECT_EQ(r.status, 0) << r.output;
    for (int rank = 0; rank < np; ++rank) EXPECT_EQ(r.rankCodes[rank], 0) << r.output;
    EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
    std::vector<Image> frames;
    for (int f = 0; f < 2; ++f) {
        char name[64];
        std::snprintf(name, sizeof name, "/np%d_%04d.exr", np, f);
        if (fileExists(dir + name)) frames.push_back(readImage(dir + name));
    }
    return frames;
}

void compareRankCounts(const std::string& name, const std::string& args, double minPsnr,
                       double maxError) {
    const std::string dir = freshDir("golden_" + name);
    const std::vector<Image> reference = render(1, args, dir);
    ASSERT_EQ(reference.size(), 2u);
    // An empty image would match anything: the scene must cover a fair part of the frame.
    for (const Image& im : reference) {
        double alpha = 0.0;
        for (int y = 0; y < im.height(); ++y)
            for (int x = 0; x < im.width(); ++x) alpha += im.at(x, y).a;
        ASSERT_GT(alpha / (double(im.width()) * im.height()), 0.1) << name << ": nearly empty";
    }
    // Render ranks 1, 2, 3, 4, 7, 8 are processes 2, 3, 4, 5, 8, 9 (one more: the host).
    for (int np : {2, 3, 4, 5, 8, 9}) {
        const std::vector<Image> frames = render(np, args, dir);
        ASSERT_EQ(frames.size(), 2u) << "np=" << np;
        for (int f = 0; f < 2; ++f) {
            const double p = psnr(reference[f], frames[f]);
            const double e = maxAbsDifference(reference[f], frames[f]);
            std::printf("%s: %d render ranks, frame %d: PSNR %.1f dB, max error %.5f\n",
                        name.c_str(), np - 1, f, p, e);
            EXPECT_GE(p, minPsnr) << "np=" << np << " frame " << f;
            EXPECT_LE(e, maxError) << "np=" << np << " frame " << f;
            if (p < minPsnr || e > maxError)
                writeImage(dir + "/diff_np" + std::to_string(np) + "_" + std::to_string(f) + ".png",
                           differenceImage(reference[f], frames[f], 50.0f));
        }
    }
}

TEST(Golden, NativeBricksMatchTheSingleRankRender) {
    compareRankCounts(
        "native",
        "--volume " + goldenVolume() + " --brick-res native --size 160x160 --early-termination 1",
        90.0, 1e-3);
}

TEST(Golden, ResampledBricksMatchTheSingleRankRender) {
    compareRankCounts(
        "resampled",
        "--volume " + goldenVolume() + " --brick-res 256 --size 160x160 --early-termination 1",
        40.0, 0.2);
}

TEST(Golden, OrthographicNativeBricksMatch) {
    compareRankCounts("ortho",
                      "--volume sphere:48 --brick-res native --size 96x80 "
                      "--parallel-scale 1.2 --sample-distance 0.03 --early-termination 1",
                      90.0, 1e-3);
}

// Every style and both methods are seamless: 3 and 8 render ranks against one process alone,
// native bricks, every sample taken (--early-termination 1, as above). One control session a
// rank count (docs/control-protocol.md) renders all 24 (style, method) pairs, each set in full
// (every style field, the clip, the method and classification) so that nothing carries over
// from the one before; a session's frames equal batch renders of the same parameters
// (tests/host/control_test.cpp). Bounds as for the native bricks above, from what they must
// catch: a sample missed or drawn twice along a seam moves its pixels by one sample's
// opacity-weighted colour, ≥ 3e-3 here, and a seam line of such pixels across the 96² image is
// ~70 dB; so max error ≤ 1e-3 and PSNR ≥ 90 dB.
TEST(Golden, EveryStyleIsRankInvariant) {
    const std::string dir = freshDir("golden_styles");
    using Json = nlohmann::json;
    // Every field of the style, at its default; each case changes some.
    const Json plain = {{"projection", "composite"},
                        {"shading", "none"},
                        {"lighting", {{"light", "headlight"}}},
                        {"silhouettes", false},
                        {"gradient_opacity", false},
                        {"depth_cue", false},
                        {"isosurfaces", Json::array()}};
    const auto with = [&](const Json& changes) {
        Json style = plain;
        style.update(changes);
        return style;
    };
    const Json noClip = {{"planes", Json::array()}, {"box", nullptr}};
    struct Case {
        std::string name;
        Json style;
        std::string classification = "pre";
        Json clip;
    };
    const Json iso = Json::array({{{"value", 0.5}, {"color", {1, 0.8, 0.3, 0.6}}},
                                  {{"value", 0.8}, {"color", {0.3, 0.6, 1, 1}}}});
    const std::vector<Case> cases = {
        {"post", plain, "post", noClip},
        {"pre", plain, "pre", noClip},
        {"phong", with({{"shading", "phong"}}), "pre", noClip},
        {"gooch", with({{"shading", "gooch"}, {"lighting", {{"light", {1, 1, 0.5}}}}}), "pre",
         noClip},
        {"silhouettes", with({{"silhouettes", true}, {"shading", "phong"}}), "pre", noClip},
        {"gradient_opacity", with({{"gradient_opacity", "ramp"}}), "pre", noClip},
        {"depth_cue", with({{"depth_cue", true}}), "pre", noClip},
        {"iso", with({{"isosurfaces", iso}, {"shading", "phong"}}), "pre", noClip},
        {"clip",
         plain,
         "pre",
         {{"planes", {{{"point", {0.1, 0, 0}}, {"normal", {-1, 0.3, 0.2}}}}},
          {"box", {-0.9, -0.9, -0.5, 0.9, 0.9, 0.9}}}},
        {"mip", with({{"projection", "mip"}}), "pre", noClip},
        {"average", with({{"projection", "average"}}), "pre", noClip},
    };
    // The minimum-intensity projection needs a table opaque at every value; it comes last, so
    // the grey ramp of the others is never replaced.
    const Json opaque = Json::array({{{"RGBPoints", {0, 0.1, 0.2, 0.9, 1, 1, 0.8, 0.2}},
                                      {"Points", {0, 0.8, 0.5, 0, 1, 0.8, 0.5, 0}}}});
    std::vector<std::string> commands, names;
    const auto render = [&](const std::string& method, const Case& c) {
        commands.push_back(Json{
            {"cmd", "set"},
            {"scene",
             {{"render", {{"method", method}, {"classification", c.classification}}},
              {"clip",
               c.clip}}}}.dump());
        commands.push_back(
            Json{{"cmd", "volume"}, {"volume", 1}, {"set", {{"style", c.style}}}}.dump());
        names.push_back(method + "_" + c.name);
        commands.push_back(Json{{"cmd", "save"}, {"file", names.back() + ".exr"}}.dump());
    };
    for (const char* method : {"raycast", "slice"})
        for (const Case& c : cases) render(method, c);
    commands.push_back(
        Json{{"cmd", "volume"}, {"volume", 1}, {"set", {{"transfer_function", opaque}}}}.dump());
    for (const char* method : {"raycast", "slice"})
        render(method, {"minip", with({{"projection", "minip"}}), "pre", noClip});
    commands.push_back(R"({"cmd": "quit"})");
    std::ofstream(dir + "/commands.jsonl") << [&] {
        std::string text;
        for (const std::string& c : commands) text += c + "\n";
        return text;
    }();

    std::vector<std::vector<Image>> images;  // [rank count][case]
    for (int np : {1, 4, 9}) {               // one process alone, a host and 3 or 8 render ranks
        const std::string out = fmt(dir, "/np", np);
        std::system(("mkdir -p '" + out + "'").c_str());
        const RunResult r =
            runKdswap(np,
                      fmt("render --volume marschner-lobb:48 --brick-res native --size 96x96 "
                          "--early-termination 1 --quiet --control stdin --out ",
                          out, "/unused.exr < ", dir, "/commands.jsonl"),
                      300);
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_EQ(r.output.find("error"), std::string::npos) << r.output;
        EXPECT_EQ(occurrences(r.output, "\"ok\":true"), commands.size()) << r.output;
        std::vector<Image> frames;
        for (const std::string& name : names) {
            ASSERT_TRUE(fileExists(out + "/" + name + ".exr")) << name << " np=" << np;
            frames.push_back(readImage(out + "/" + name + ".exr"));
        }
        images.push_back(std::move(frames));
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
        const Image& one = images[0][c];
        double alpha = 0.0;
        for (int i = 0; i < one.width() * one.height(); ++i) alpha += one.rgba()[i].a;
        EXPECT_GT(alpha / (96.0 * 96.0), 0.05) << names[c] << ": nearly empty";
        for (int i = 1; i < 3; ++i) {
            const int ranks = i == 1 ? 3 : 8;
            const double p = psnr(one, images[i][c]);
            const double e = maxAbsDifference(one, images[i][c]);
            std::printf("%s: %d render ranks: PSNR %.1f dB, max error %.2g\n", names[c].c_str(),
                        ranks, p, e);
            EXPECT_GE(p, 90.0) << names[c] << " at " << ranks << " render ranks";
            EXPECT_LE(e, 1e-3) << names[c] << " at " << ranks << " render ranks";
            if (p < 90.0 || e > 1e-3)
                writeImage(fmt(dir, "/diff_", names[c], "_", ranks, ".png"),
                           differenceImage(one, images[i][c], 50.0f));
        }
    }
}

// The two transports of the compositor give the same image bit for bit: in binary swap every
// pixel sees the same blends in the same order whether the partner's pixels arrive by message
// or are read in its frame. 3 and 4 render ranks (with and without the fold), depth on; the
// --stats metadata says which ran.
TEST(Golden, SharedWindowAndMessagesAgreeExactly) {
    const std::string dir = freshDir("golden_transports");
    for (int np : {4, 5}) {
        std::vector<Image> images;
        for (const char* transport : {"", "--no-shared"}) {
            const std::string stats = dir + "/stats.json";
            const std::string out = dir + "/t" + std::to_string(images.size()) + ".exr";
            const RunResult r =
                runKdswap(np,
                          std::string("render --volume sphere:40 --brick-res native "
                                      "--size 90x70 "
                                      "--depth --exr-pixel float --quiet --out ") +
                              out + " --stats " + stats + " " + transport,
                          120);
            ASSERT_EQ(r.status, 0) << r.output;
            images.push_back(readImage(out));
            std::ifstream in(stats);
            nlohmann::json j;
            in >> j;
            EXPECT_EQ(j["compositing"].get<std::string>(),
                      *transport ? "messages" : "shared window")
                << j.dump();
            // Which way the rounds went: all by messages with --no-shared; in the window on
            // one machine; across the nodes of the cluster tests, some by messages.
            const nlohmann::json& rounds = j["frames"][0]["rounds"];
            const int inPlace = rounds["in_place"], byMessage = rounds["messages"];
            const bool cluster = std::getenv("KDSWAP_TEST_MPIEXEC") != nullptr;
            if (*transport) {
                EXPECT_EQ(inPlace, 0) << j.dump();
                EXPECT_GT(byMessage, 0) << j.dump();
            } else if (cluster) {
                EXPECT_GT(byMessage, 0) << j.dump();  // in place only where partners share one
            } else {
                EXPECT_GT(inPlace, 0) << j.dump();
                EXPECT_EQ(byMessage, 0) << j.dump();
            }
            // Every rank's peak memory: a process with its frames and GL context (> 16 MiB),
            // below this machine's memory.
            ASSERT_EQ(j["peak_memory_mib_by_rank"].size(), static_cast<std::size_t>(np));
            for (const double mib : j["peak_memory_mib_by_rank"]) {
                EXPECT_GT(mib, 16.0);
                EXPECT_LT(mib, 1024.0 * 1024.0);
            }
        }
        EXPECT_EQ(maxAbsDifference(images[0], images[1]), 0.0) << "np=" << np;
        ASSERT_TRUE(images[0].hasDepth() && images[1].hasDepth());
        long long depthDiffers = 0;
        for (int y = 0; y < images[0].height(); ++y)
            for (int x = 0; x < images[0].width(); ++x)
                depthDiffers += images[0].depthAt(x, y) != images[1].depthAt(x, y);
        EXPECT_EQ(depthDiffers, 0) << "np=" << np;
    }
}

// --half-messages: with --no-shared every round and the gather go by message, so each pixel
// meets at most one half rounding a blend (3 blends with 4 render ranks) and one in the gather:
// each adds at most 2^−12 to colour and alpha (values in [0, 1]), the over-blend passes an
// input's colour-plus-alpha error on at most once, so every channel is within
// 3·2·(2^−12 + 3·2^−24) + 2^−12 ≈ 1.7e-3 of the float composite (tests/compositor/
// strategies_test.cpp derives the same). Bits must differ (the option did something), and a
// brick lost or doubled (≥ 0.3 here) is far outside.
TEST(Golden, HalfMessagesStayWithinTheirBound) {
    const std::string dir = freshDir("golden_half");
    std::vector<Image> images;
    for (const char* half : {"", "--half-messages"}) {
        const std::string out = dir + "/h" + std::to_string(images.size()) + ".exr";
        const RunResult r = runKdswap(5,
                                      std::string("render --volume sphere:40 --brick-res native "
                                                  "--size 90x70 "
                                                  "--exr-pixel float --no-shared --quiet --out ") +
                                          out + " " + half,
                                      120);
        ASSERT_EQ(r.status, 0) << r.output;
        images.push_back(readImage(out));
    }
    const double bound = 3 * 2 * (1.0 / 4096 + 3.0 / (1 << 24)) + 1.0 / 4096;
    const double e = maxAbsDifference(images[0], images[1]);
    std::printf("half messages: max difference %.6f (bound %.6f)\n", e, bound);
    EXPECT_GT(e, 0.0);
    EXPECT_LE(e, bound);
}

// Compressed inputs are decoded once a node and scattered to its render ranks
// (node/brick_read.h), legacy VTK is read by byte ranges, VTK XML by zlib blocks, TIFF by
// deflate strips and HDF5 by hyperslabs of deflated 64³ chunks on each rank (a slab of a chunk's
// depth, at most 288²·2·64 bytes = 10.1 MiB, + a chunk + 1 MiB of chunk cache beside the brick):
// the images must equal the uncompressed NIfTI's bit for bit at 1 and
// 4 render ranks, and no render rank may hold the volume. The volume, 288³ int16, is 46 MiB as
// stored and 182 MiB as floats; a rank's brick with ghosts is about a quarter of the floats. The
// decoding rank holds a slab and its parts beside its brick (≤ 2·(8 MiB + a slice) + zlib's
// buffers, node/brick_read.h), so each rank's peak may exceed its peak on the uncompressed file
// by that, plus 8 MiB for the allocator: 25 MiB in all, where a rank holding the decoded file
// (46 MiB, as before this path) or its floats fails. Under AddressSanitizer, whose quarantine
// keeps freed slabs, only the images are compared, and the volume is 96³: the reads of every
// format's regions (several HDF5 chunks a brick, partial ones at the faces, TIFF strips, VTK
// blocks) are what the sanitizers check there, and the memory bounds, which need the volume to
// dwarf a slab, run in the Release build (docs/RELIABILITY.md#what-runs-where).
TEST(Golden, EveryStoredFormatMatchesAndNoRankHoldsTheVolume) {
#if defined(__SANITIZE_ADDRESS__)
    const bool checkMemory = false;
    const int n = 96;
#else
    const bool checkMemory = true;
    const int n = 288;
#endif
    const std::string dir = freshDir("golden_compressed");
    VolumeInfo info;
    info.dims = glm::ivec3(n);
    info.type = ScalarType::I16;
    VolumeRegion field;
    field.box = info.indexBox();
    field.values.resize(static_cast<std::size_t>(field.box.voxelCount()));
    const double scale = 288.0 / n;  // the same field at either size
    std::size_t i = 0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x, ++i) {
                const double px = x * scale, py = y * scale, pz = z * scale;
                const double r = std::hypot(px - 144.0, py - 130.0, pz - 150.0) / 144.0;
                field.values[i] = static_cast<float>(
                    std::round(1000.0 * std::max(0.0, 1.0 - r) + 90.0 * std::sin(0.21 * px) +
                               60.0 * std::cos(0.17 * py + 0.05 * pz)));
            }
    writeNifti(dir + "/v.nii", info, field);
    writeNifti(dir + "/v.nii.gz", info, field);
    writeNrrd(dir + "/v.nrrd", info, field, true);
    writeVtk(dir + "/v.vtk", info, field, false);
    VtiWriteOptions zlib;
    zlib.compressor = "zlib";
    writeVti(dir + "/v.vti", info, field, zlib);
    TiffWriteOptions deflate;
    deflate.compression = 8;  // COMPRESSION_ADOBE_DEFLATE, strips of 3 rows
    writeTiff(dir + "/v.tif", info, field, deflate);
    Hdf5WriteOptions chunks;  // as kdswap generate writes them: 64^3, shuffled and deflated
    chunks.chunk = glm::ivec3(64);
    chunks.shuffle = true;
    chunks.deflate = 4;
    writeHdf5(dir + "/v.h5", info, field, chunks);
    field = VolumeRegion{};
    const std::string args = " --brick-res 64 --size 96x96 --exr-pixel float --quiet --stats ";
    struct Run {
        Image image;
        std::vector<double> peakMib;
    };
    const auto run = [&](int np, const std::string& file) {
        const std::string out = dir + "/" + file + std::to_string(np) + ".exr";
        const std::string stats = out + ".json";
        const RunResult r = runKdswap(
            np, "render --volume " + dir + "/" + file + args + stats + " --out " + out, 180);
        EXPECT_EQ(r.status, 0) << r.output;
        Run result;
        if (r.status != 0) return result;
        result.image = readImage(out);
        std::ifstream in(stats);
        nlohmann::json j;
        in >> j;
        for (const double mib : j["peak_memory_mib_by_rank"]) result.peakMib.push_back(mib);
        return result;
    };
    for (int np : {2, 5}) {
        const Run plain = run(np, "v.nii");
        ASSERT_EQ(plain.peakMib.size(), static_cast<std::size_t>(np));
        for (const char* file : {"v.nii.gz", "v.nrrd", "v.vtk", "v.vti", "v.tif", "v.h5"}) {
            SCOPED_TRACE(fmt(file, " np=", np));
            const Run compressed = run(np, file);
            ASSERT_EQ(compressed.peakMib.size(), static_cast<std::size_t>(np));
            EXPECT_EQ(maxAbsDifference(plain.image, compressed.image), 0.0);
            for (int rank = 1; rank < np && checkMemory; ++rank) {
                std::printf("%s np=%d rank %d: peak %.1f MiB (uncompressed %.1f MiB)\n", file, np,
                            rank, compressed.peakMib[rank], plain.peakMib[rank]);
                EXPECT_LE(compressed.peakMib[rank], plain.peakMib[rank] + 25.0) << "rank " << rank;
            }
        }
    }
}

}  // namespace
}  // namespace kdswap::test
