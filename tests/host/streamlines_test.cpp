// `kdswap streamlines` across ranks: the lines of 2, 3 and 8 ranks equal the lines of one (to
// 1e-12; they are the same bits), one line a seed, seeds on a brick's face included; the file is
// VTK PolyData with its arrays; bad input is one line from the host, a non-zero exit from every
// rank and no file. And `render --derive`: a vector field's derived scalar, computed per brick
// from its ghosts, renders as the same scalar computed over the whole grid.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "src/flow/derived_fields.h"
#include "src/image.h"
#include "src/io/volume_io.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

struct ReadLines {
    std::vector<std::vector<glm::dvec3>> lines;
    std::vector<float> scalar;  // the named point array, when asked for
};

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The appended array `name` of a .vtp that kdswap wrote (UInt64 header, raw).
template <class T>
std::vector<T> appendedArray(const std::string& text, const std::string& name) {
    const std::size_t tag = text.find("Name=\"" + name + "\"");
    EXPECT_NE(tag, std::string::npos) << name;
    if (tag == std::string::npos) return {};
    const std::size_t at = text.find("offset=\"", tag) + 8;
    const long long offset = std::stoll(text.substr(at));
    const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, text.data() + data + offset, 8);
    std::vector<T> values(bytes / sizeof(T));
    std::memcpy(values.data(), text.data() + data + offset + 8, bytes);
    return values;
}

ReadLines readVtp(const std::string& path, const std::string& scalar = "") {
    const std::string text = slurp(path);
    ReadLines out;
    const std::vector<double> points = appendedArray<double>(text, "Points");
    const std::vector<std::int64_t> offsets = appendedArray<std::int64_t>(text, "offsets");
    std::int64_t first = 0;
    for (std::int64_t end : offsets) {
        out.lines.emplace_back();
        for (std::int64_t i = first; i < end; ++i)
            out.lines.back().emplace_back(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
        first = end;
    }
    if (!scalar.empty()) out.scalar = appendedArray<float>(text, scalar);
    return out;
}

double largestDifference(const ReadLines& a, const ReadLines& b) {
    EXPECT_EQ(a.lines.size(), b.lines.size());
    double worst = 0.0;
    for (std::size_t l = 0; l < std::min(a.lines.size(), b.lines.size()); ++l) {
        EXPECT_EQ(a.lines[l].size(), b.lines[l].size()) << "line " << l;
        for (std::size_t i = 0; i < std::min(a.lines[l].size(), b.lines[l].size()); ++i)
            worst = std::max(worst, glm::length(a.lines[l][i] - b.lines[l][i]));
    }
    return worst;
}

TEST(Streamlines, EveryRankCountGivesTheOneRankLines) {
    const std::string dir = freshDir("streamlines");
    ASSERT_EQ(runKdswap(1, "generate rotation:33 " + dir + "/r.vti").status, 0);
    // Seven seeds on x = −1/32, the face between the two bricks of 2 ranks (voxel boundary
    // 15.5), circles about z crossing every brick's faces; a fixed step, 64 a revolution.
    const std::string fixed = "streamlines --volume " + dir +
                              "/r.vti --seeds line:-0.03125,-0.9,0.1,-0.03125,0.9,0.1,7 "
                              "--step-time 0.09817477042468103 --max-steps 70 --scalar "
                              "vorticity-z --quiet --out " +
                              dir;
    const std::string adaptive =
        "streamlines --volume abc:40 --seeds density:200 --integrator "
        "rk45 --tolerance 1e-7 --max-steps 300 --quiet --out " +
        dir;
    ReadLines fixedOne, adaptiveOne;
    for (int np : {1, 2, 3, 8}) {
        SCOPED_TRACE(np);
        const std::string n = std::to_string(np);
        RunResult r =
            runKdswap(np, fixed + "/fixed" + n + ".vtp --stats " + dir + "/s" + n + ".json");
        ASSERT_EQ(r.status, 0) << r.output;
        r = runKdswap(np, adaptive + "/adaptive" + n + ".vtp");
        ASSERT_EQ(r.status, 0) << r.output;
        const ReadLines f = readVtp(dir + "/fixed" + n + ".vtp", "vorticity-z");
        const ReadLines a = readVtp(dir + "/adaptive" + n + ".vtp");
        EXPECT_EQ(f.lines.size(), 7u) << "one line a seed";
        for (const auto& line : f.lines) EXPECT_EQ(line.size(), 71u);
        for (float w : f.scalar) EXPECT_NEAR(w, 2.0f, 1e-5f);
        if (np == 1) {
            fixedOne = f;
            adaptiveOne = a;
            EXPECT_GT(a.lines.size(), 150u);
            continue;
        }
        EXPECT_LE(largestDifference(f, fixedOne), 1e-12);
        EXPECT_LE(largestDifference(a, adaptiveOne), 1e-12);
        const std::string stats = slurp(dir + "/s" + n + ".json");
        EXPECT_EQ(stats.find("\"handoffs\": 0,"), std::string::npos) << "lines crossed bricks";
    }
    // The middle seed, (−1/32, 0, 0.1), is on a circle of radius 1/32 that closes after 64 steps.
    const auto& middle = fixedOne.lines[3];
    EXPECT_LT(glm::length(middle[64] - middle[0]), 6e-6 * 0.03125);
}

TEST(BadInputStreamlines, BadInputIsOneLineFromEveryRankAndNoFile) {
    const std::string dir = freshDir("streamlines_bad");
    const std::string out = " --out " + dir + "/x.vtp";
    for (const auto& [args, needle] :
         {std::pair<std::string, std::string>{"--volume sphere:9 --seeds point:0,0,0" + out,
                                              "holds scalars: expected a vector field"},
          {"--volume rotation:9 --seeds spiral:3" + out, "--seeds 'spiral:3'"},
          {"--volume rotation:9 --seeds point:0,0,0 --out " + dir + "/x.vtk", "expected a .vtp"},
          {"--volume " + dir + "/none.vti --seeds point:0,0,0" + out, "none.vti: cannot open"},
          {"--volume rotation:33 --seeds point:0.5,0,0 --step-time 10" + out,
           "expected at most 60"},
          {"--volume rotation:9 --seeds point:0,0,0 --integrator euler" + out, "rk4 or rk45"},
          {"--volume rotation:9 --seeds points:" + dir + "/none.txt" + out,
           "none.txt: cannot read the seed points"}}) {
        const RunResult r = runKdswap(3, "streamlines " + args, 60);
        SCOPED_TRACE(args + ": " + r.output);
        for (int code : r.rankCodes) EXPECT_EQ(code, 1);
        EXPECT_NE(r.output.find(needle), std::string::npos) << needle;
        EXPECT_EQ(occurrences(r.output, "error: "), 1u);
        EXPECT_TRUE(listDir(dir).empty()) << "nothing written";
    }
}

TEST(UnitDerive, ADerivedFieldRendersAsTheSameScalarComputedWhole) {
    const std::string dir = freshDir("derive");
    ASSERT_EQ(runKdswap(1, "generate abc:33 " + dir + "/abc.vti").status, 0);
    // The Q-criterion of the whole grid, computed here, as a scalar file (spacing 1/16: exact
    // in NIfTI's float header, so both volumes stand in the same place).
    auto whole = openScalarVolume(dir + "/abc.vti", nullptr, "q-criterion");
    writeNifti(dir + "/q.nii", whole->info(), whole->read(whole->info().indexBox()));
    const std::string args = " --size 64x64 --exr-pixel float --quiet --out ";
    RunResult r = runKdswap(
        4, "render --volume " + dir + "/abc.vti --derive q-criterion" + args + dir + "/d.exr");
    ASSERT_EQ(r.status, 0) << r.output;
    r = runKdswap(4, "render --volume " + dir + "/q.nii" + args + dir + "/w.exr");
    ASSERT_EQ(r.status, 0) << r.output;
    const Image derived = readImage(dir + "/d.exr"), wholeImage = readImage(dir + "/w.exr");
    EXPECT_EQ(maxAbsDifference(derived, wholeImage), 0.0);
    EXPECT_GT(maxAbsDifference(derived, Image(64, 64)), 0.05) << "something was drawn";
    r = runKdswap(2, "render --volume sphere:9 --derive speed --quiet --out " + dir + "/x.png");
    EXPECT_NE(r.output.find("holds scalars"), std::string::npos) << r.output;
    EXPECT_EQ(occurrences(r.output, "error: "), 1u);
}

}  // namespace
}  // namespace kdswap::test

namespace kdswap::test {
namespace {

// Pixels of `a` and `b` whose largest channel differs by more than `threshold`.
long long pixelsApart(const Image& a, const Image& b, float threshold) {
    long long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const glm::vec4 p = a.at(x, y), q = b.at(x, y);
            const glm::vec4 d = glm::abs(p - q);
            n += std::max({d.r, d.g, d.b, d.a}) > threshold;
        }
    return n;
}

TEST(Strokes, StrokesOverTheVolumeAreTheSameAtEveryRankCount) {
    // Red strokes, opaque at the head, circling the z axis across every brick's faces, over the
    // faint volume of the speed. A stroke segment missing at a face, or drawn by two bricks,
    // changes pixels along it by its opacity (0.15 at the tail to 1 at the head): the bound,
    // no pixel apart by more than 0.1, catches one; a stroke shortened by 1 % at each end, the
    // length of one segment, is shown to exceed it by far.
    const std::string dir = freshDir("strokes");
    const std::string base =
        "render --volume rotation:48 --derive speed --opacity-unit-distance 4 --strokes "
        "density:200 --stroke-style plain --stroke-color 1,0,0 --stroke-width 3 --size 192x192 "
        "--exr-pixel float --quiet";
    const auto render = [&](int np, const std::string& more, const std::string& name) {
        const RunResult r = runKdswap(np, base + more + " --out " + dir + "/" + name + ".exr");
        EXPECT_EQ(r.status, 0) << r.output;
        EXPECT_EQ(occurrences(r.output, "warning: "), 0u) << r.output;
        return readImage(dir + "/" + name + ".exr");
    };
    const Image one = render(1, " --stroke-length 1 --stroke-opacity 1", "one");
    const Image bare = render(1, " --stroke-length 1 --stroke-opacity 0", "bare");
    EXPECT_GT(pixelsApart(one, bare, 0.5f), 1000) << "the strokes are drawn";
    const Image shorter = render(1, " --stroke-length 0.98 --stroke-opacity 1", "shorter");
    EXPECT_GT(pixelsApart(one, shorter, 0.1f), 50) << "the bound catches a missing segment";
    for (int np : {4, 9}) {
        const Image many =
            render(np, " --stroke-length 1 --stroke-opacity 1", "np" + std::to_string(np));
        EXPECT_EQ(pixelsApart(one, many, 0.1f), 0) << np - 1 << " render ranks";
    }
}

TEST(BadInputStrokes, WhatStrokesCannotDoIsOneLine) {
    const std::string dir = freshDir("strokes_bad");
    for (const auto& [args, needle] :
         {std::pair<std::string, std::string>{"--volume sphere:9 --strokes density:10",
                                              "strokes are the streamlines of a vector field"},
          {"--volume rotation:9 --strokes density:10 --method slice", "expected --method raycast"},
          {"--volume rotation:9 --strokes grid:2,2,2", "expected density:N[:FIELD]"},
          {"--volume rotation:9 --strokes density:10 --stroke-color purple",
           "expected pencil, speed, direction or r,g,b"},
          {"--volume rotation:9 --strokes density:10 --stroke-width 0", "a positive number"}}) {
        const RunResult r = runKdswap(3, "render " + args + " --quiet --out " + dir + "/x.png", 60);
        SCOPED_TRACE(args + ": " + r.output);
        for (int code : r.rankCodes) EXPECT_EQ(code, 1);
        EXPECT_NE(r.output.find(needle), std::string::npos) << needle;
        EXPECT_EQ(occurrences(r.output, "error: "), 1u);
        EXPECT_TRUE(listDir(dir).empty()) << "nothing written";
    }
}

}  // namespace
}  // namespace kdswap::test

namespace kdswap::test {
namespace {

TEST(Strokes, ASessionChangesThemLiveAsABatchRenderDrawsThem) {
    // The viewer's stroke controls send these `volume` commands: the width redraws, a new length
    // traces the strokes again; each saved frame equals a batch render with the same flags.
    const std::string dir = freshDir("strokes_control");
    const std::string flags =
        "--volume rotation:32 --derive speed --opacity-unit-distance 4 "
        "--strokes density:150 --stroke-style plain --size 96x96";
    writeText(dir + "/commands.jsonl",
              "{\"id\": 1, \"cmd\": \"save\", \"file\": \"s0.exr\"}\n"
              "{\"id\": 2, \"cmd\": \"volume\", \"volume\": 1, \"set\": {\"strokes\": "
              "{\"width\": 4}}}\n"
              "{\"id\": 3, \"cmd\": \"save\", \"file\": \"s1.exr\"}\n"
              "{\"id\": 4, \"cmd\": \"volume\", \"volume\": 1, \"set\": {\"strokes\": "
              "{\"length\": 0.4, \"color\": \"speed\"}}}\n"
              "{\"id\": 5, \"cmd\": \"save\", \"file\": \"s2.exr\"}\n"
              "{\"id\": 6, \"cmd\": \"quit\"}\n");
    const RunResult session = runKdswap(3, "render " + flags + " --control stdin --out " + dir +
                                               "/unused.png < " + dir + "/commands.jsonl");
    ASSERT_EQ(session.status, 0) << session.output;
    EXPECT_EQ(
        occurrences(session.output, "\"ok\": true") + occurrences(session.output, "\"ok\":true"),
        6u)
        << session.output;
    const std::vector<std::string> batches = {"", " --stroke-width 4",
                                              " --stroke-width 4 --stroke-length 0.4 "
                                              "--stroke-color speed"};
    for (std::size_t i = 0; i < batches.size(); ++i) {
        const std::string out = dir + "/b" + std::to_string(i) + ".exr";
        const RunResult b = runKdswap(3, "render " + flags + batches[i] + " --quiet --out " + out);
        ASSERT_EQ(b.status, 0) << b.output;
        const Image saved = readImage(dir + "/s" + std::to_string(i) + ".exr");
        EXPECT_LE(maxAbsDifference(saved, readImage(out)), 1e-6) << i;
    }
    EXPECT_GT(maxAbsDifference(readImage(dir + "/s0.exr"), readImage(dir + "/s1.exr")), 0.1);
    EXPECT_GT(maxAbsDifference(readImage(dir + "/s1.exr"), readImage(dir + "/s2.exr")), 0.1);
}

}  // namespace
}  // namespace kdswap::test

namespace kdswap::test {
namespace {

TEST(Streamlines, PathlinesThroughTheDoubleGyreAreTheSameAtEveryRankCount) {
    const std::string dir = freshDir("pathlines");
    const std::string args =
        "streamlines --volume double-gyre:33 --pathlines --seeds "
        "line:0.2,0.3,0.1,1.8,0.7,0.1,9 --step-time 0.05 --max-steps 400 "
        "--quiet --out " +
        dir;
    ReadLines one;
    for (int np : {1, 3}) {
        const RunResult r = runKdswap(np, args + "/p" + std::to_string(np) + ".vtp");
        ASSERT_EQ(r.status, 0) << r.output;
        const ReadLines lines = readVtp(dir + "/p" + std::to_string(np) + ".vtp");
        ASSERT_EQ(lines.lines.size(), 9u);
        // The series spans 10 time units: 200 steps of 0.05, then the lines end.
        for (const auto& l : lines.lines) EXPECT_EQ(l.size(), 201u);
        if (np == 1)
            one = lines;
        else
            EXPECT_LE(largestDifference(lines, one), 1e-12);
    }
    const RunResult bad = runKdswap(2,
                                    "streamlines --volume rotation:9 --pathlines --seeds "
                                    "point:0,0,0 --quiet --out " +
                                        dir + "/x.vtp");
    EXPECT_NE(bad.output.find("--pathlines needs a time series"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace kdswap::test
