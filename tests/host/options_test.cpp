// Command-line and scene parsing: flags override the scene, ParaView camera names, sequences.
#include "host/options.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::host {
namespace {

Command parse(std::vector<std::string> args) {
    args.insert(args.begin(), "kdswap");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return parseCommandLine(static_cast<int>(argv.size()), argv.data());
}

TEST(UnitOptions, FlagsParse) {
    const Command c =
        parse({"render", "--volume", "sphere:32", "--size", "640x480", "--camera-position", "1,2,3",
               "--parallel-scale", "2.5", "--brick-res", "native", "--frames", "4", "--orbit", "90",
               "--background", "0.1,0.2,0.3", "--out", "x.exr"});
    ASSERT_EQ(c.kind, CommandKind::Render);
    const RenderOptions& o = c.render;
    EXPECT_EQ(o.volume, "sphere:32");
    EXPECT_EQ(o.width, 640);
    EXPECT_EQ(o.height, 480);
    EXPECT_EQ(o.camera.position, glm::dvec3(1, 2, 3));
    EXPECT_TRUE(o.cameraGiven.position);
    EXPECT_FALSE(o.cameraGiven.focalPoint);
    EXPECT_TRUE(o.camera.parallelProjection);
    EXPECT_DOUBLE_EQ(o.camera.parallelScale, 2.5);
    EXPECT_TRUE(o.brickRes.native);
    EXPECT_EQ(o.frames, 4);
    EXPECT_DOUBLE_EQ(o.orbitDegrees, 90.0);
    EXPECT_FLOAT_EQ(o.background.g, 0.2f);
}

TEST(UnitOptions, DefaultsAreResampledPerspective) {
    const RenderOptions o = parse({"render", "--volume", "sphere"}).render;
    EXPECT_FALSE(o.brickRes.native);
    EXPECT_EQ(o.brickRes.res, 256);
    EXPECT_FALSE(o.camera.parallelProjection);
    EXPECT_DOUBLE_EQ(o.camera.viewAngle, 30.0);
    EXPECT_EQ(o.width, 512);
}

TEST(UnitOptions, SceneFileWithFlagOverrides) {
    const std::string dir = test::freshDir("options_scene");
    test::writeText(dir + "/scene.json", R"({
        "volume": {"path": "data/v.raw", "raw": {"dims": [4, 5, 6], "type": "u16",
                   "spacing": [1, 2, 3], "endian": "big", "skip": 8}, "brick_res": 128},
        "transfer_function": "ct",
        "camera": {"position": [0, 0, 9], "focal_point": [1, 1, 1], "view_up": [0, 1, 0],
                   "parallel_projection": true, "parallel_scale": 3, "view_angle": 20},
        "render": {"sample_distance": 0.5, "opacity_unit_distance": 2},
        "image": {"size": [300, 200], "background": [1, 1, 1]},
        "animation": {"frames": 3, "orbit": 30},
        "output": {"path": "out.png", "stats": "s.json"}
    })");
    const RenderOptions o =
        parse({"render", "--scene", dir + "/scene.json", "--size", "100x50"}).render;
    EXPECT_EQ(o.volume, dir + "/data/v.raw");
    ASSERT_TRUE(o.raw.has_value());
    EXPECT_EQ(o.raw->dims, glm::ivec3(4, 5, 6));
    EXPECT_EQ(o.raw->type, ScalarType::U16);
    EXPECT_TRUE(o.raw->bigEndian);
    EXPECT_EQ(o.raw->skipBytes, 8);
    EXPECT_EQ(o.brickRes.res, 128);
    EXPECT_NE(o.transferFunction.find("presets/ct.json"), std::string::npos);
    EXPECT_TRUE(o.camera.parallelProjection);
    EXPECT_DOUBLE_EQ(o.camera.parallelScale, 3.0);
    EXPECT_EQ(o.camera.focalPoint, glm::dvec3(1, 1, 1));
    EXPECT_DOUBLE_EQ(*o.sampleDistance, 0.5);
    EXPECT_EQ(o.width, 100);  // the flag wins
    EXPECT_EQ(o.height, 50);
    EXPECT_EQ(o.frames, 3);
    EXPECT_EQ(o.out, dir + "/out.png");
    EXPECT_EQ(o.stats, dir + "/s.json");
}

TEST(UnitOptions, BadFlagsNameTheFlag) {
    auto message = [](std::vector<std::string> args) {
        try {
            parse(args);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message({"render", "--size", "12"}).find("--size"), std::string::npos);
    EXPECT_NE(message({"render", "--brick-res", "0"}).find("--brick-res"), std::string::npos);
    EXPECT_NE(message({"render", "--camera-position", "1,2"}).find("--camera-position"),
              std::string::npos);
    EXPECT_NE(message({"render", "--raw-type", "u8"}).find("--raw-dims"), std::string::npos);
    EXPECT_NE(message({"render", "--bogus"}).find("bogus"), std::string::npos);
}

TEST(UnitInfo, PrintsDimsTypeSpacingOriginAndRange) {
    const test::RunResult r = test::runKdswap(1, "info marschner-lobb:41", 60);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("dims:    41 41 41"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("spacing: 0.05 0.05 0.05"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("origin:  -1 -1 -1"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("range:"), std::string::npos) << r.output;
}

TEST(UnitStats, OrbitWritesEveryFrameAndPerPhaseTimings) {
    const std::string dir = test::freshDir("stats");
    const test::RunResult r =
        test::runKdswap(3,
                        "render --volume sphere:24 --size 64x48 --frames 3 --orbit 90 --out " +
                            dir + "/o.png --stats " + dir + "/s.json",
                        120);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* f : {"/o_0000.png", "/o_0001.png", "/o_0002.png"})
        EXPECT_TRUE(test::fileExists(dir + f)) << f;
    EXPECT_NE(r.output.find("frame 2  total"), std::string::npos) << r.output;
    std::ifstream in(dir + "/s.json");
    const nlohmann::json stats = nlohmann::json::parse(in);
    ASSERT_EQ(stats["frames"].size(), 3u);
    for (int f = 0; f < 3; ++f) {
        const nlohmann::json& frame = stats["frames"][f];
        EXPECT_EQ(frame["frame"], f);
        EXPECT_GT(frame["total_s"].get<double>(), 0.0);
        for (const char* phase : {"broadcast", "render", "composite", "gather", "write"}) {
            const nlohmann::json& p = frame["phases"][phase];
            EXPECT_LE(p["min"].get<double>(), p["median"].get<double>()) << phase;
            EXPECT_LE(p["median"].get<double>(), p["max"].get<double>()) << phase;
        }
        EXPECT_EQ(frame["phases"]["render"]["ranks"], 2);  // render ranks only
        EXPECT_EQ(frame["phases"]["write"]["ranks"], 1);   // the host only
        EXPECT_EQ(frame["phases"]["gather"]["ranks"], 3);  // everyone
        // CPU seconds over all 3 ranks: ordered, and the sum at least 3 times the minimum.
        const nlohmann::json& cpu = frame["cpu_s"];
        EXPECT_GE(cpu["min"].get<double>(), 0.0);
        EXPECT_LE(cpu["min"].get<double>(), cpu["median"].get<double>());
        EXPECT_LE(cpu["median"].get<double>(), cpu["max"].get<double>());
        EXPECT_GE(cpu["sum"].get<double>(), 3 * cpu["min"].get<double>());
        EXPECT_LE(cpu["sum"].get<double>(), 3 * cpu["max"].get<double>() + 1e-12);
        EXPECT_GT(cpu["max"].get<double>(), 0.0);  // the render ranks did work
    }
    EXPECT_EQ(stats["render_ranks"], 2);
}

TEST(UnitOptions, FramePaths) {
    EXPECT_EQ(framePath("a/b.png", 0, 1), "a/b.png");
    EXPECT_EQ(framePath("a/b.png", 7, 36), "a/b_0007.png");
    EXPECT_EQ(framePath("a.b/c", 2, 3), "a.b/c_0002");
}

}  // namespace
}  // namespace kdswap::host
