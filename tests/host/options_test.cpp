// Command-line and scene parsing: flags override the scene, ParaView camera names, sequences;
// every method and style flag and scene field lands in its RenderOptions field, flags override
// scene fields one by one, and unknown or mistyped style fields are rejected naming the field.
#include "host/options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "host/command_line.h"
#include "host/frame_loop.h"
#include "host/scene_file.h"
#include "host/setup.h"
#include "src/image.h"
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
    EXPECT_EQ(o.first().volume, "sphere:32");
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
    EXPECT_EQ(o.first().volume, dir + "/data/v.raw");
    ASSERT_TRUE(o.first().raw.has_value());
    EXPECT_EQ(o.first().raw->dims, glm::ivec3(4, 5, 6));
    EXPECT_EQ(o.first().raw->type, ScalarType::U16);
    EXPECT_TRUE(o.first().raw->bigEndian);
    EXPECT_EQ(o.first().raw->skipBytes, 8);
    EXPECT_EQ(o.brickRes.res, 128);
    EXPECT_NE(o.first().transferFunction.find("presets/ct.json"), std::string::npos);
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
    auto message = [](const std::vector<std::string>& args) {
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

// kdswap compare: PSNR over RGBA with a peak of 1, the largest channel difference and the
// pixels beyond the threshold, for two images whose difference is known.
TEST(UnitCompare, ReportsPsnrLargestDifferenceAndPixelsOverThreshold) {
    const std::string dir = test::freshDir("compare");
    Image a(4, 2), b(4, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x)
            a.at(x, y) = b.at(x, y) = glm::vec4(0.25f * x, 0.5f, 0.1f, 1.0f);
    b.at(1, 0).r += 0.5f;    // over the threshold
    b.at(2, 1).g += 0.005f;  // under it
    writeImage(dir + "/a.exr", a);
    writeImage(dir + "/b.exr", b);
    const double mse = (0.5 * 0.5 + 0.005 * 0.005) / (4.0 * 8.0);
    char expected[160];
    std::snprintf(expected, sizeof expected,
                  "PSNR %.2f dB, max channel difference 0.50000, 1 of 8 pixels differ by more "
                  "than 0.01",
                  10.0 * std::log10(1.0 / mse));
    const test::RunResult r = test::runKdswap(
        1, "compare " + dir + "/a.exr " + dir + "/b.exr --diff " + dir + "/d.png", 60);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output << "\nexpected " << expected;
    EXPECT_TRUE(test::fileExists(dir + "/d.png"));
    // Two pixels over a threshold of 0.001; identical images: +inf.
    EXPECT_NE(
        test::runKdswap(1, "compare " + dir + "/a.exr " + dir + "/b.exr --threshold 0.001", 60)
            .output.find("2 of 8 pixels"),
        std::string::npos);
    EXPECT_NE(test::runKdswap(1, "compare " + dir + "/a.exr " + dir + "/a.exr", 60)
                  .output.find("PSNR inf dB, max channel difference 0.00000, 0 of 8"),
              std::string::npos);
    // Sizes that differ: one line naming the second file, every rank non-zero.
    writeImage(dir + "/small.exr", Image(2, 2));
    const test::RunResult bad =
        test::runKdswap(2, "compare " + dir + "/a.exr " + dir + "/small.exr", 60);
    EXPECT_NE(bad.status, 0);
    for (const int code : bad.rankCodes) EXPECT_EQ(code, 1) << bad.output;
    EXPECT_NE(
        bad.output.find(dir + "/small.exr: 2x2; expected the size of " + dir + "/a.exr (4x2)"),
        std::string::npos)
        << bad.output;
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

// parse() of a command line written as one string of space-separated words.
Command parseWords(const std::string& line) {
    std::vector<std::string> args;
    std::istringstream in(line);
    for (std::string w; in >> w;) args.push_back(w);
    return parse(args);
}

// The message of the kdswap::Error that parsing `args` (then validating the style) throws.
std::string errorOf(std::vector<std::string> args) {
    try {
        validateStyle(parse(std::move(args)).render);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

void expectVec(const glm::vec3& got, const glm::vec3& want, const char* what) {
    EXPECT_NEAR(got.x, want.x, 1e-6) << what;
    EXPECT_NEAR(got.y, want.y, 1e-6) << what;
    EXPECT_NEAR(got.z, want.z, 1e-6) << what;
}

TEST(UnitStyleOptions, DefaultsWithoutStyleFlags) {
    const RenderOptions o = parse({"render", "--volume", "sphere"}).render;
    EXPECT_EQ(o.method, RenderMethod::Raycast);
    EXPECT_EQ(o.classification, Classification::Pre);
    EXPECT_FLOAT_EQ(o.earlyTermination, 0.99f);
    EXPECT_TRUE(o.emptySpaceSkipping);
    EXPECT_TRUE(o.occlusionPass);
    EXPECT_EQ(o.first().style.projection, Projection::Composite);
    EXPECT_EQ(o.first().style.shading, Shading::None);
    EXPECT_TRUE(o.first().style.lighting.headlight);
    EXPECT_FALSE(o.first().style.silhouettes.enabled);
    EXPECT_FALSE(o.first().style.gradientOpacity);
    EXPECT_FALSE(o.first().style.depthCue.enabled);
    EXPECT_FALSE(o.first().depthCueRangeGiven);
    EXPECT_EQ(o.first().style.isoCount, 0);
    EXPECT_FALSE(o.clip.active());
    EXPECT_TRUE(o.clip.capping);
    EXPECT_EQ(errorOf({"render", "--volume", "sphere"}), "no error");
}

TEST(UnitStyleOptions, EveryStyleFlagParses) {
    const RenderOptions o =
        parseWords(
            "render --volume sphere --method slice --classification post --early-termination 0.8 "
            "--no-empty-space-skipping --no-occlusion-pass --shading gooch "
            "--lighting 0.1,0.2,0.3,8 --light 0,3,4 --gooch-cool 0.1,0.2,0.3 "
            "--gooch-warm 0.4,0.5,0.6 --gooch-alpha 0.7 --gooch-beta 0.9 --silhouettes "
            "--silhouette-color 0.2,0.3,0.4 --silhouette-threshold 0.6 "
            "--silhouette-sharpness 3.5 --silhouette-gradient 0.05 --gradient-opacity step "
            "--depth-cue --depth-cue-near 0.9,0.8,0.7 --depth-cue-far 0.1,0.2,0.3 "
            "--depth-cue-range 2,9 --depth-cue-strength 0.4 --iso 0.25 "
            "--iso 0.5:0.1,0.2,0.3,0.4 --clip-plane 1,2,3,0,0,2 --clip-plane 0,0,0,1,1,0 "
            "--clip-box -1,-2,-3,4,5,6 --no-capping")
            .render;
    EXPECT_EQ(o.method, RenderMethod::Slice);
    EXPECT_EQ(o.classification, Classification::Post);
    EXPECT_FLOAT_EQ(o.earlyTermination, 0.8f);
    EXPECT_FALSE(o.emptySpaceSkipping);
    EXPECT_FALSE(o.occlusionPass);
    const VolumeStyle& s = o.first().style;
    EXPECT_EQ(s.shading, Shading::Gooch);
    EXPECT_FLOAT_EQ(s.lighting.ambient, 0.1f);
    EXPECT_FLOAT_EQ(s.lighting.diffuse, 0.2f);
    EXPECT_FLOAT_EQ(s.lighting.specular, 0.3f);
    EXPECT_FLOAT_EQ(s.lighting.shininess, 8.0f);
    EXPECT_FALSE(s.lighting.headlight);
    expectVec(s.lighting.direction, {0.0f, 0.6f, 0.8f}, "--light is normalised");
    expectVec(s.gooch.cool, {0.1f, 0.2f, 0.3f}, "--gooch-cool");
    expectVec(s.gooch.warm, {0.4f, 0.5f, 0.6f}, "--gooch-warm");
    EXPECT_FLOAT_EQ(s.gooch.alpha, 0.7f);
    EXPECT_FLOAT_EQ(s.gooch.beta, 0.9f);
    EXPECT_TRUE(s.silhouettes.enabled);
    expectVec(s.silhouettes.colour, {0.2f, 0.3f, 0.4f}, "--silhouette-color");
    EXPECT_FLOAT_EQ(s.silhouettes.threshold, 0.6f);
    EXPECT_FLOAT_EQ(s.silhouettes.sharpness, 3.5f);
    EXPECT_FLOAT_EQ(s.silhouettes.gradient, 0.05f);
    EXPECT_TRUE(s.gradientOpacity);
    EXPECT_EQ(o.first().gradientOpacity, "step");
    EXPECT_TRUE(o.first().gradientOpacityJson.empty());
    EXPECT_TRUE(s.depthCue.enabled);
    expectVec(s.depthCue.nearColour, {0.9f, 0.8f, 0.7f}, "--depth-cue-near");
    expectVec(s.depthCue.farColour, {0.1f, 0.2f, 0.3f}, "--depth-cue-far");
    EXPECT_FLOAT_EQ(s.depthCue.near, 2.0f);
    EXPECT_FLOAT_EQ(s.depthCue.far, 9.0f);
    EXPECT_TRUE(o.first().depthCueRangeGiven);
    EXPECT_FLOAT_EQ(s.depthCue.strength, 0.4f);
    ASSERT_EQ(s.isoCount, 2);
    EXPECT_FLOAT_EQ(s.iso[0].value, 0.25f);
    EXPECT_EQ(s.iso[0].rgba, glm::vec4(1.0f));  // default: white, opaque
    EXPECT_FLOAT_EQ(s.iso[1].value, 0.5f);
    EXPECT_EQ(s.iso[1].rgba, glm::vec4(0.1f, 0.2f, 0.3f, 0.4f));
    ASSERT_EQ(o.clip.planeCount, 2);
    EXPECT_EQ(o.clip.planes[0].point, glm::dvec3(1, 2, 3));
    EXPECT_EQ(o.clip.planes[0].normal, glm::dvec3(0, 0, 1));  // normalised
    EXPECT_NEAR(o.clip.planes[1].normal.x, std::sqrt(0.5), 1e-15);
    EXPECT_NEAR(o.clip.planes[1].normal.y, std::sqrt(0.5), 1e-15);
    EXPECT_TRUE(o.clip.box);
    EXPECT_EQ(o.clip.boxWorld.lo, glm::dvec3(-1, -2, -3));
    EXPECT_EQ(o.clip.boxWorld.hi, glm::dvec3(4, 5, 6));
    EXPECT_FALSE(o.clip.capping);
    EXPECT_EQ(errorOf({"render", "--volume", "sphere", "--early-termination", "1"}), "no error");

    // Every projection and shading name, and the flags that switch things back on.
    for (const char* p : {"composite", "mip", "minip", "average"})
        EXPECT_STREQ(
            projectionName(parse({"render", "--projection", p}).render.first().style.projection),
            p);
    for (const char* sh : {"none", "phong", "gooch"})
        EXPECT_STREQ(shadingName(parse({"render", "--shading", sh}).render.first().style.shading),
                     sh);
    EXPECT_TRUE(parse({"render", "--occlusion-pass"}).render.occlusionPass);
    EXPECT_TRUE(parse({"render", "--light", "headlight"}).render.first().style.lighting.headlight);
    EXPECT_EQ(parse({"render", "--gradient-opacity", "a/go.json"}).render.first().gradientOpacity,
              "a/go.json");
}

// A scene setting every method, style and clip field, in both the short (bool) and the object
// forms where there are two.
std::string styleScene(const std::string& dir) {
    std::string path = dir + "/style.json";
    test::writeText(path, R"({
        "volume": {"path": "sphere", "style": {
            "projection": "minip", "shading": "phong",
            "lighting": {"ambient": 0.05, "diffuse": 0.6, "specular": 0.45, "shininess": 40,
                         "light": [3, 0, 4]},
            "gooch": {"cool": [0, 0.1, 0.2], "warm": [0.9, 0.8, 0], "alpha": 0.15, "beta": 0.35},
            "silhouettes": {"color": [0.5, 0.4, 0.3], "threshold": 0.3, "sharpness": 5,
                            "gradient": 0.2},
            "gradient_opacity": "go/points.json",
            "depth_cue": {"near_color": [1, 1, 0.5], "far_color": [0, 0, 0.5],
                          "range": [1, 20], "strength": 0.25},
            "isosurfaces": [{"value": 0.1}, {"value": 0.7, "color": [0.2, 0.4, 0.6, 0.8]}]}},
        "render": {"method": "slice", "classification": "post", "early_termination": 0.95,
                   "empty_space_skipping": false, "occlusion_pass": false},
        "clip": {"planes": [{"point": [0, 1, 0], "normal": [0, -3, 0]}],
                 "box": [0, 0, 0, 1, 2, 3], "capping": false}
    })");
    return path;
}

TEST(UnitStyleOptions, EverySceneFieldParses) {
    const std::string dir = test::freshDir("options_style_scene");
    const RenderOptions o = parse({"render", "--scene", styleScene(dir)}).render;
    EXPECT_EQ(o.method, RenderMethod::Slice);
    EXPECT_EQ(o.classification, Classification::Post);
    EXPECT_FLOAT_EQ(o.earlyTermination, 0.95f);
    EXPECT_FALSE(o.emptySpaceSkipping);
    EXPECT_FALSE(o.occlusionPass);
    const VolumeStyle& s = o.first().style;
    EXPECT_EQ(s.projection, Projection::Minip);
    EXPECT_EQ(s.shading, Shading::Phong);
    EXPECT_FLOAT_EQ(s.lighting.ambient, 0.05f);
    EXPECT_FLOAT_EQ(s.lighting.diffuse, 0.6f);
    EXPECT_FLOAT_EQ(s.lighting.specular, 0.45f);
    EXPECT_FLOAT_EQ(s.lighting.shininess, 40.0f);
    EXPECT_FALSE(s.lighting.headlight);
    expectVec(s.lighting.direction, {0.6f, 0.0f, 0.8f}, "light");
    expectVec(s.gooch.cool, {0.0f, 0.1f, 0.2f}, "gooch.cool");
    expectVec(s.gooch.warm, {0.9f, 0.8f, 0.0f}, "gooch.warm");
    EXPECT_FLOAT_EQ(s.gooch.alpha, 0.15f);
    EXPECT_FLOAT_EQ(s.gooch.beta, 0.35f);
    EXPECT_TRUE(s.silhouettes.enabled);  // an object without "enabled" turns them on
    expectVec(s.silhouettes.colour, {0.5f, 0.4f, 0.3f}, "silhouettes.color");
    EXPECT_FLOAT_EQ(s.silhouettes.threshold, 0.3f);
    EXPECT_FLOAT_EQ(s.silhouettes.sharpness, 5.0f);
    EXPECT_FLOAT_EQ(s.silhouettes.gradient, 0.2f);
    EXPECT_TRUE(s.gradientOpacity);
    EXPECT_EQ(o.first().gradientOpacity, dir + "/go/points.json");  // relative to the scene
    EXPECT_TRUE(s.depthCue.enabled);
    expectVec(s.depthCue.nearColour, {1.0f, 1.0f, 0.5f}, "depth_cue.near_color");
    expectVec(s.depthCue.farColour, {0.0f, 0.0f, 0.5f}, "depth_cue.far_color");
    EXPECT_FLOAT_EQ(s.depthCue.near, 1.0f);
    EXPECT_FLOAT_EQ(s.depthCue.far, 20.0f);
    EXPECT_TRUE(o.first().depthCueRangeGiven);
    EXPECT_FLOAT_EQ(s.depthCue.strength, 0.25f);
    ASSERT_EQ(s.isoCount, 2);
    EXPECT_FLOAT_EQ(s.iso[0].value, 0.1f);
    EXPECT_EQ(s.iso[0].rgba, glm::vec4(1.0f));
    EXPECT_EQ(s.iso[1].rgba, glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
    ASSERT_EQ(o.clip.planeCount, 1);
    EXPECT_EQ(o.clip.planes[0].point, glm::dvec3(0, 1, 0));
    EXPECT_EQ(o.clip.planes[0].normal, glm::dvec3(0, -1, 0));
    EXPECT_TRUE(o.clip.box);
    EXPECT_EQ(o.clip.boxWorld.hi, glm::dvec3(1, 2, 3));
    EXPECT_FALSE(o.clip.capping);
    // "box": null turns the box off (the viewer's box unchecked: a partial set that left the
    // field out would keep the session's box), and leaves the rest of the clip as it was.
    RenderOptions off = o;
    applySceneJson(nlohmann::json::parse(R"({"clip": {"box": null}})"), "scene", ".", off);
    EXPECT_FALSE(off.clip.box);
    EXPECT_EQ(off.clip.planeCount, 1);
    EXPECT_FALSE(off.clip.capping);

    // The short forms, a preset and inline points.
    test::writeText(dir + "/short.json", R"({"volume": {"path": "sphere", "style": {
        "silhouettes": true, "depth_cue": true, "gradient_opacity": "ramp",
        "lighting": {"light": "headlight"}}}})");
    const RenderOptions b = parse({"render", "--scene", dir + "/short.json"}).render;
    EXPECT_TRUE(b.first().style.silhouettes.enabled);
    EXPECT_TRUE(b.first().style.depthCue.enabled);
    EXPECT_FALSE(b.first().depthCueRangeGiven);
    EXPECT_EQ(b.first().gradientOpacity, "ramp");  // a preset, not a path
    EXPECT_TRUE(b.first().style.lighting.headlight);
    test::writeText(dir + "/inline.json", R"({"volume": {"path": "sphere", "style": {
        "silhouettes": {"enabled": false}, "depth_cue": {"enabled": false},
        "gradient_opacity": {"Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}}}})");
    const RenderOptions c = parse({"render", "--scene", dir + "/inline.json"}).render;
    EXPECT_FALSE(c.first().style.silhouettes.enabled);
    EXPECT_FALSE(c.first().style.depthCue.enabled);
    EXPECT_TRUE(c.first().style.gradientOpacity);
    EXPECT_TRUE(c.first().gradientOpacity.empty());
    EXPECT_EQ(nlohmann::json::parse(c.first().gradientOpacityJson),
              nlohmann::json::parse(R"({"Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]})"));
    EXPECT_EQ(c.first().gradientOpacityWhat, dir + "/inline.json: volume.style.gradient_opacity");
}

TEST(UnitStyleOptions, FlagsOverrideSceneFieldsOneByOne) {
    const std::string dir = test::freshDir("options_style_override");
    const RenderOptions o = parse({"render",
                                   "--scene",
                                   styleScene(dir),
                                   "--method",
                                   "raycast",
                                   "--lighting",
                                   "0.3,0.3,0.3,2",
                                   "--light",
                                   "headlight",
                                   "--occlusion-pass",
                                   "--projection",
                                   "composite",
                                   "--iso",
                                   "0.9",
                                   "--clip-plane",
                                   "5,5,5,1,0,0",
                                   "--gradient-opacity",
                                   "ramp",
                                   "--silhouette-threshold",
                                   "0.9",
                                   "--depth-cue-strength",
                                   "1"})
                                .render;
    // The flags win ...
    EXPECT_EQ(o.method, RenderMethod::Raycast);
    EXPECT_FLOAT_EQ(o.first().style.lighting.ambient, 0.3f);
    EXPECT_FLOAT_EQ(o.first().style.lighting.shininess, 2.0f);
    EXPECT_TRUE(o.first().style.lighting.headlight);
    EXPECT_TRUE(o.occlusionPass);
    EXPECT_EQ(o.first().style.projection, Projection::Composite);
    ASSERT_EQ(o.first().style.isoCount, 1);
    EXPECT_FLOAT_EQ(o.first().style.iso[0].value, 0.9f);
    ASSERT_EQ(o.clip.planeCount, 1);
    EXPECT_EQ(o.clip.planes[0].point, glm::dvec3(5, 5, 5));
    EXPECT_EQ(o.first().gradientOpacity, "ramp");
    EXPECT_FLOAT_EQ(o.first().style.silhouettes.threshold, 0.9f);
    EXPECT_FLOAT_EQ(o.first().style.depthCue.strength, 1.0f);
    // ... and every field no flag named keeps the scene's value.
    EXPECT_EQ(o.classification, Classification::Post);
    EXPECT_FLOAT_EQ(o.earlyTermination, 0.95f);
    EXPECT_FALSE(o.emptySpaceSkipping);
    EXPECT_EQ(o.first().style.shading, Shading::Phong);
    EXPECT_FLOAT_EQ(o.first().style.gooch.alpha, 0.15f);
    EXPECT_TRUE(o.first().style.silhouettes.enabled);
    EXPECT_FLOAT_EQ(o.first().style.silhouettes.sharpness, 5.0f);
    EXPECT_FLOAT_EQ(o.first().style.depthCue.far, 20.0f);
    EXPECT_TRUE(o.clip.box);
    EXPECT_FALSE(o.clip.capping);
    // A file flag replaces the scene's inline points.
    test::writeText(dir + "/inline.json", R"({"volume": {"path": "sphere", "style": {
        "gradient_opacity": {"Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}}}})");
    const RenderOptions g =
        parse({"render", "--scene", dir + "/inline.json", "--gradient-opacity", "x/g.json"}).render;
    EXPECT_EQ(g.first().gradientOpacity, "x/g.json");
    EXPECT_TRUE(g.first().gradientOpacityJson.empty());
}

TEST(UnitStyleOptions, UnknownOrMistypedSceneFieldsNameTheField) {
    const std::string dir = test::freshDir("options_style_bad");
    const std::string scene = dir + "/s.json";
    auto sceneError = [&](const std::string& json) {
        test::writeText(scene, json);
        return errorOf({"render", "--scene", scene});
    };
    const auto style = [](const std::string& fields) {
        return R"({"volume": {"path": "sphere", "style": {)" + fields + "}}}";
    };
    const std::pair<std::string, std::string> cases[] = {
        {style(R"("shadng": "phong")"), "volume.style: unknown field 'shadng'; expected one of"},
        {style(R"("lighting": {"ambiant": 1})"), "volume.style.lighting: unknown field 'ambiant'"},
        {style(R"("gooch": {"coool": [0, 0, 0]})"), "volume.style.gooch: unknown field 'coool'"},
        {style(R"("silhouettes": {"colour": [0, 0, 0]})"),
         "volume.style.silhouettes: unknown field 'colour'"},
        {style(R"("depth_cue": {"near": 1})"), "volume.style.depth_cue: unknown field 'near'"},
        {style(R"("isosurfaces": [{"value": 1, "colour": [0, 0, 0, 1]}])"),
         "volume.style.isosurfaces[0]: unknown field 'colour'"},
        {style(R"("isosurfaces": [{"color": [0, 0, 0, 1]}])"),
         "volume.style.isosurfaces[0]: missing field 'value'"},
        {R"({"volume": {"path": "sphere"}, "clip": {"plane": []}})", "clip: unknown field 'plane'"},
        {R"({"clip": {"planes": [{"point": [0, 0, 0], "norm": [0, 0, 1]}]}})",
         "clip.planes[0]: unknown field 'norm'"},
        {R"({"render": {"early_terminaton": 0.5}})", "render: unknown field 'early_terminaton'"},
        // Wrong types.
        {style(R"("shading": 3)"), "volume.style.shading: expected a string"},
        {style(R"("projection": ["mip"])"), "volume.style.projection: expected a string"},
        {style(R"("silhouettes": 3)"), "volume.style.silhouettes: expected a JSON object"},
        {style(R"("depth_cue": "yes")"), "volume.style.depth_cue: expected a JSON object"},
        {style(R"("isosurfaces": {"value": 1})"), "volume.style.isosurfaces: expected a list"},
        {style(R"("gradient_opacity": 3)"), "volume.style.gradient_opacity: expected"},
        {style(R"("lighting": {"ambient": "low"})"),
         "volume.style.lighting.ambient: expected a finite number"},
        {style(R"("lighting": {"light": "sun"})"), "volume.style.lighting.light"},
        {style(R"("gooch": {"cool": [0, 0]})"), "volume.style.gooch.cool: expected [r, g, b]"},
        {style(R"("silhouettes": {"enabled": 1})"),
         "volume.style.silhouettes.enabled: expected true or false"},
        {style(R"("depth_cue": {"range": [5, 1]})"), "volume.style.depth_cue.range"},
        {style(R"("isosurfaces": [{"value": 1, "color": [0, 0, 0, 2]}])"),
         "volume.style.isosurfaces[0].color: expected [r, g, b, a] in [0,1]"},
        {style(R"("style": 1)"), "volume.style: unknown field 'style'"},
        {R"({"volume": {"path": "sphere", "style": []}})", "volume.style: expected a JSON object"},
        {R"({"render": {"method": "raytrace"}})",
         "render.method 'raytrace': expected 'raycast' or 'slice'"},
        {R"({"render": {"early_termination": "x"}})",
         "render.early_termination: expected a finite number"},
        {R"({"render": {"occlusion_pass": "no"}})",
         "render.occlusion_pass: expected true or false"},
        {R"({"clip": {"box": [0, 0, 0, 1, 1]}})", "clip.box: expected [x0, y0, z0, x1, y1, z1]"},
        {R"({"clip": {"box": [0, 0, 0, 0, 1, 1]}})", "clip.box: expected x0,y0,z0,x1,y1,z1 with"},
        {R"({"clip": {"planes": [{"point": [0, 0, 0], "normal": [0, 0, 0]}]}})",
         "clip.planes[0]: the normal is zero"},
        {R"({"clip": {"capping": 1}})", "clip.capping: expected true or false"},
        // Out of range: the line names the field, not the flag of the same meaning.
        {R"({"render": {"early_termination": 0}})",
         "render.early_termination 0: expected an opacity in (0, 1]"},
        {style(R"("lighting": {"ambient": -1})"),
         "volume.style.lighting.ambient -1: expected a number ≥ 0"},
        {style(R"("lighting": {"shininess": 0})"),
         "volume.style.lighting.shininess 0: expected a positive number"},
        {style(R"("gooch": {"beta": -0.5})"),
         "volume.style.gooch.beta -0.5: expected a number ≥ 0"},
        {style(R"("silhouettes": {"threshold": 1.5})"),
         "volume.style.silhouettes.threshold 1.5: expected a number in (0, 1]"},
        {style(R"("silhouettes": {"sharpness": 0})"),
         "volume.style.silhouettes.sharpness 0: expected a positive number"},
        {style(R"("silhouettes": {"gradient": -1})"),
         "volume.style.silhouettes.gradient -1: expected a |gradient| ≥ 0"},
        {style(R"("depth_cue": {"strength": 2})"),
         "volume.style.depth_cue.strength 2: expected a number in [0, 1]"},
        {style(R"("projection": "mip", "isosurfaces": [{"value": 1}])"),
         "isosurfaces (--iso, volume.style.isosurfaces) need the composite projection"},
    };
    for (const auto& [json, needle] : cases) {
        const std::string msg = sceneError(json);
        EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n  for " << json;
        if (msg.rfind("isosurfaces (", 0) != 0) {  // the one check across two fields
            EXPECT_EQ(msg.rfind(scene, 0), 0u) << "must name the scene file first: " << msg;
        }
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

TEST(UnitStyleOptions, BadStyleFlagsNameTheFlag) {
    const std::pair<std::vector<std::string>, std::string> cases[] = {
        {{"--method", "bogus"}, "--method 'bogus': expected 'raycast' or 'slice'"},
        {{"--classification", "x"}, "--classification 'x': expected 'post' or 'pre'"},
        {{"--projection", "x"}, "--projection 'x': expected"},
        {{"--shading", "x"}, "--shading 'x': expected 'none', 'phong' or 'gooch'"},
        {{"--lighting", "1,2,3"}, "--lighting '1,2,3': expected four numbers"},
        {{"--lighting", "-1,1,1,1"}, "expected ambient, diffuse, specular ≥ 0"},
        {{"--lighting", "1,1,1,0"}, "shininess > 0"},
        {{"--light", "0,0,0"}, "--light: the direction is zero"},
        {{"--light", "up"}, "--light 'up': expected three numbers"},
        {{"--gooch-cool", "2,0,0"}, "--gooch-cool '2,0,0': expected r,g,b in [0,1]"},
        {{"--gooch-alpha", "-1"}, "--gooch-alpha -1: expected a number ≥ 0"},
        {{"--gooch-beta", "-2"}, "--gooch-beta -2: expected a number ≥ 0"},
        {{"--density", "0"}, "--density 0: expected a positive number"},
        {{"--silhouette-threshold", "0"}, "--silhouette-threshold 0: expected a number in (0, 1]"},
        {{"--silhouette-threshold", "1.5"}, "--silhouette-threshold 1.5"},
        {{"--silhouette-sharpness", "0"}, "--silhouette-sharpness 0"},
        {{"--silhouette-gradient", "-1"}, "--silhouette-gradient -1"},
        {{"--depth-cue-strength", "2"}, "--depth-cue-strength 2: expected a number in [0, 1]"},
        {{"--depth-cue-range", "5,1"}, "--depth-cue-range '5,1': expected near < far"},
        {{"--early-termination", "0"}, "--early-termination 0: expected an opacity in (0, 1]"},
        {{"--early-termination", "1.5"}, "--early-termination 1.5"},
        {{"--iso", "1", "--iso", "2", "--iso", "3", "--iso", "4", "--iso", "5"},
         "--iso: 5 isosurfaces; expected at most 4"},
        {{"--iso", "bad"}, "--iso 'bad': expected VALUE or VALUE:r,g,b,a"},
        {{"--iso", "0.5:1,1,1"}, "--iso '0.5:1,1,1': expected VALUE:r,g,b,a"},
        {{"--iso", "0.5:1,1,1,2"}, "--iso '0.5:1,1,1,2': expected r,g,b,a in [0,1]"},
        {{"--iso", "0.5", "--projection", "mip"},
         "isosurfaces (--iso, volume.style.isosurfaces) need the composite projection "
         "(--projection, volume.style.projection), not mip"},
        {{"--clip-plane", "0,0,0,0,0,0"}, "--clip-plane '0,0,0,0,0,0': the normal is zero"},
        {{"--clip-plane", "0,0,0,1"}, "--clip-plane '0,0,0,1': expected six numbers"},
        {{"--clip-box", "1,0,0,1,1,1"}, "--clip-box '1,0,0,1,1,1': expected x0,y0,z0,x1,y1,z1"},
    };
    for (const auto& [flags, needle] : cases) {
        std::vector<std::string> args = {"render", "--volume", "sphere"};
        args.insert(args.end(), flags.begin(), flags.end());
        const std::string msg = errorOf(args);
        EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n  for " << flags[0];
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    // Seven clip planes: at most six.
    std::vector<std::string> seven = {"render"};
    for (int i = 0; i < 7; ++i) seven.insert(seven.end(), {"--clip-plane", "0,0,0,0,0,1"});
    EXPECT_NE(errorOf(seven).find("--clip-plane: 7 planes; expected at most 6"), std::string::npos);
}

// The gradient-opacity table is resolved on the host once the data range is known
// (resolveScene): presets scale with 10% of the transfer function's range per smallest voxel
// spacing, scene files resolve against the scene's folder, inline points become the table.
HostState sceneHost(const std::string& scenePath) {
    HostState h;
    h.options = parse({"render", "--scene", scenePath}).render;
    h.volume.dims = {16, 16, 16};
    h.volume.spacing = {0.5, 1.0, 2.0};
    h.volumes.resize(1);
    return h;
}

// The data range [lo, hi] of the one volume.
std::vector<VolumeData> range(double lo, double hi) {
    VolumeData d;
    d.min = lo, d.max = hi;
    return {d};
}

TEST(UnitStyleOptions, SceneGradientOpacityResolves) {
    const std::string dir = test::freshDir("options_go_resolve");
    // The default grey ramp over the data range [0, 10]: scale 0.1·10/0.5 = 2.
    test::writeText(dir + "/ramp.json", R"({"volume": {"path": "sphere", "style": {
        "gradient_opacity": "ramp"}}})");
    HostState ramp = sceneHost(dir + "/ramp.json");
    const Scene a = resolveScene(ramp, range(0.0, 10.0));
    EXPECT_DOUBLE_EQ(a.gradientOpacity.max, 2.0);
    EXPECT_NEAR(a.gradientOpacity.lookup(1.0), 0.5, 1e-6);
    // A file beside the scene, and the same points inline.
    const std::string points = "[0, 0, 0.5, 0, 4, 1, 0.5, 0]";
    test::writeText(dir + "/go.json", "{\"Points\": " + points + "}");
    test::writeText(dir + "/file.json", R"({"volume": {"path": "sphere", "style": {
        "gradient_opacity": "go.json"}}})");
    test::writeText(dir + "/inline.json",
                    R"({"volume": {"path": "sphere", "style": {"gradient_opacity": {"Points": )" +
                        points + "}}}}");
    for (const char* name : {"/file.json", "/inline.json"}) {
        HostState h = sceneHost(dir + name);
        const Scene s = resolveScene(h, range(0.0, 10.0));
        EXPECT_DOUBLE_EQ(s.gradientOpacity.max, 4.0) << name;
        EXPECT_NEAR(s.gradientOpacity.lookup(1.0), 0.25, 1e-6) << name;
    }
}

// A preset name from the scene that is not a preset: the line names the scene file and its
// field, not the flag the user never typed.
TEST(UnitStyleOptions, SceneGradientOpacityPresetErrorNamesTheSceneField) {
    const std::string dir = test::freshDir("options_go_preset");
    test::writeText(dir + "/s.json", R"({"volume": {"path": "sphere", "style": {
        "gradient_opacity": "rmp"}}})");
    HostState h = sceneHost(dir + "/s.json");
    try {
        resolveScene(h, range(0.0, 10.0));
        ADD_FAILURE() << "no error for an unknown preset";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind(dir + "/s.json: volume.style.gradient_opacity", 0), 0u) << msg;
        EXPECT_NE(msg.find("'rmp'"), std::string::npos) << msg;
    }
}

// Inline points with a negative |gradient| are refused as the same points in a file are.
TEST(UnitStyleOptions, SceneInlineGradientPointsAreValidatedLikeAFile) {
    const std::string dir = test::freshDir("options_go_negative");
    test::writeText(dir + "/s.json", R"({"volume": {"path": "sphere", "style": {
        "gradient_opacity": {"Points": [-1, 0, 0.5, 0, 1, 1, 0.5, 0]}}}})");
    HostState h = sceneHost(dir + "/s.json");
    try {
        resolveScene(h, range(0.0, 10.0));
        ADD_FAILURE() << "no error for a negative |gradient|";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("volume.style.gradient_opacity"), std::string::npos) << msg;
        EXPECT_NE(msg.find("negative"), std::string::npos) << msg;
    }
}

}  // namespace
}  // namespace kdswap::host

namespace kdswap::host {
namespace {

// Per-volume flags follow their --volume; the scene's flags apply wherever they stand; flags
// before the first --volume belong to the first volume.
TEST(UnitVolumeOptions, RepeatedVolumesTakeTheFlagsThatFollowThem) {
    const RenderOptions o =
        parse({"render", "--tf",     "mri",       "--volume", "a.nii",    "--shading",
               "phong",  "--volume", "b.nii",     "--tf",     "ct",       "--size",
               "64x48",  "--label",  "--shading", "gooch",    "--hidden", "--volume=c.nii",
               "--iso",  "0.5",      "--fusion",  "priority"})
            .render;
    ASSERT_EQ(o.volumeCount(), 3);
    EXPECT_EQ(o.first().volume, "a.nii");
    EXPECT_NE(o.first().transferFunction.find("mri.json"), std::string::npos);
    EXPECT_EQ(o.first().style.shading, Shading::Phong);
    EXPECT_FALSE(o.first().label);
    const VolumeOptions& b = o.volumes[1];
    EXPECT_EQ(b.volume, "b.nii");
    EXPECT_NE(b.transferFunction.find("ct.json"), std::string::npos);
    EXPECT_TRUE(b.label);
    EXPECT_FALSE(b.visible);
    EXPECT_EQ(b.style.shading, Shading::Gooch);
    const VolumeOptions& c = o.volumes[2];
    EXPECT_EQ(c.volume, "c.nii");
    EXPECT_EQ(c.style.isoCount, 1);
    EXPECT_EQ(o.first().style.isoCount, 0);
    EXPECT_EQ(o.width, 64);
    EXPECT_EQ(o.height, 48);
    EXPECT_EQ(o.fusion, Fusion::Priority);
}

// The scene's "volumes": each entry a volume object; flags override field by field.
TEST(UnitVolumeOptions, SceneVolumesAndTheirOverrides) {
    const std::string dir = test::freshDir("options_volumes");
    test::writeText(dir + "/s.json", R"({"fusion": "alternate", "volumes": [
        {"path": "a.nii", "transfer_function": "mri", "style": {"shading": "phong"}},
        {"path": "b.nii", "label": {"table": "lut.txt", "hide": [3, 4], "opacity": 0.5},
         "visible": false, "transform": [[0, -1, 0, 5], [1, 0, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]]}]})");
    const RenderOptions o = parse({"render", "--scene", dir + "/s.json", "--volume", "x.nii",
                                   "--volume", "y.nii", "--label-opacity", "0.25"})
                                .render;
    ASSERT_EQ(o.volumeCount(), 2);
    EXPECT_EQ(o.fusion, Fusion::Alternate);
    EXPECT_EQ(o.first().volume, "x.nii");
    EXPECT_EQ(o.first().style.shading, Shading::Phong);
    const VolumeOptions& b = o.volumes[1];
    EXPECT_EQ(b.volume, "y.nii");
    EXPECT_TRUE(b.label);
    EXPECT_EQ(b.labelTable, dir + "/lut.txt");
    EXPECT_EQ(b.labelHide, (std::vector<int>{3, 4}));
    EXPECT_DOUBLE_EQ(b.labelOpacity, 0.25);
    EXPECT_FALSE(b.visible);
    ASSERT_TRUE(b.transform.has_value());
    EXPECT_EQ((*b.transform)[3], glm::dvec4(5, 6, 7, 1));
    EXPECT_EQ((*b.transform)[0], glm::dvec4(0, 1, 0, 0));
}

// A scene's volume paths are relative to the scene file; of an HDF5 name only the file part is
// (its dataset path is inside the file); generators and absolute paths stay as written.
TEST(UnitVolumeOptions, SceneVolumePathsResolveAgainstTheSceneFolder) {
    const std::string dir = test::freshDir("options_paths");
    test::writeText(dir + "/s.json", R"({"volumes": [{"path": "data/v.h5:/g/d"}, {"path": "w.h5"},
        {"path": "/abs/x.h5:/d"}, {"path": "sphere:32"}]})");
    const RenderOptions o = parse({"render", "--scene", dir + "/s.json"}).render;
    ASSERT_EQ(o.volumeCount(), 4);
    EXPECT_EQ(o.volumes[0].volume, dir + "/data/v.h5:/g/d");
    EXPECT_EQ(o.volumes[1].volume, dir + "/w.h5");
    EXPECT_EQ(o.volumes[2].volume, "/abs/x.h5:/d");
    EXPECT_EQ(o.volumes[3].volume, "sphere:32");
}

}  // namespace
}  // namespace kdswap::host
