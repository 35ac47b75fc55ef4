// `kdswap bench composite` end to end at three ranks: every strategy checked once against the
// serial reference (--check fails the run otherwise), the JSON holding the documented keys.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

// The failure contract of bad input (as bad_input_test.cpp's): exit code 1 from every rank
// within 30 s and exactly one error line, naming the flag and what was expected.
void expectBadFlag(int ranks, const std::string& args, const std::string& needle) {
    const RunResult r = runKdswap(ranks, "bench composite " + args, 30);
    SCOPED_TRACE(args + ": " + r.output);
    EXPECT_NE(r.status, 124) << "timed out: a rank is blocked";
    ASSERT_EQ(r.rankCodes.size(), static_cast<std::size_t>(ranks));
    for (int rank = 0; rank < ranks; ++rank)
        EXPECT_EQ(r.rankCodes[rank], 1) << "rank " << rank << " (-1: it never reported)";
    EXPECT_LT(r.seconds, 30.0);
    EXPECT_EQ(occurrences(r.output, "error: "), 1u);
    EXPECT_NE(r.output.find(needle), std::string::npos)
        << "expected the message to name " << needle;
}

TEST(UnitBenchComposite, AllStrategiesCheckAndWriteJson) {
    const std::string dir = freshDir("bench_composite");
    const std::string json = dir + "/out.json";
    const RunResult r =
        runKdswap(3,
                  "bench composite --frames 2 --size 256x256 --strategy all --rle --depth --check "
                  "--json " +
                      json);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
    std::ifstream in(json);
    ASSERT_TRUE(in) << json;
    nlohmann::json j;
    in >> j;
    for (const char* s : {"binary-swap", "binary-swap-23", "radix-k k=4", "direct-send"}) {
        ASSERT_TRUE(j.contains(s)) << s;
        const auto& c = j[s];
        for (const char* key : {"median_ms", "p95_ms", "bytes_per_rank", "ideal_ms", "phases"})
            EXPECT_TRUE(c.contains(key)) << s << " " << key;
        for (const char* phase : {"blend", "encode", "communicate", "gather"})
            EXPECT_TRUE(c["phases"].contains(phase)) << s << " " << phase;
        EXPECT_TRUE(c["check"]["passed"].get<bool>()) << s;
        EXPECT_GT(c["bytes_per_rank"].get<double>(), 0.0) << s;
    }
}

// Images dumped from a real render (render --dump-images) composite, checked, with --from.
TEST(UnitBenchComposite, FromARendersDumpedImages) {
    const std::string dir = freshDir("bench_from");
    const RunResult render =
        runKdswap(4, "render --volume sphere:32 --size 96x64 --quiet --dump-images " + dir +
                         " --out " + dir + "/frame.png");
    ASSERT_EQ(render.status, 0) << render.output;
    for (int r = 0; r < 3; ++r) {
        EXPECT_TRUE(fileExists(dir + "/rank_" + std::to_string(r) + ".exr")) << r;
        EXPECT_TRUE(fileExists(dir + "/rank_" + std::to_string(r) + ".json")) << r;
    }
    const RunResult bench =
        runKdswap(3, "bench composite --from " + dir + " --format rgba32f --frames 2 --check");
    ASSERT_EQ(bench.status, 0) << bench.output;
    EXPECT_NE(bench.output.find("check ok"), std::string::npos) << bench.output;
}

// A dump only one rank lacks: that rank fails alone while the others read theirs, and the
// ranks agree before any collective, so every rank ends with one line naming the file.
TEST(BadInputBenchComposite, ADumpMissingOnOneRankEndsEveryRank) {
    const std::string dir = freshDir("bench_from_missing");
    const RunResult render =
        runKdswap(4, "render --volume sphere:32 --size 96x64 --quiet --dump-images " + dir +
                         " --out " + dir + "/frame.png");
    ASSERT_EQ(render.status, 0) << render.output;
    ASSERT_EQ(std::remove((dir + "/rank_2.exr").c_str()), 0);
    expectBadFlag(3, "--from " + dir + " --format rgba32f --frames 2", "rank_2.exr");
}

// The transports: frames in the machine's shared window (every round in place), pretend
// two-rank nodes (in place inside, messages between) and messages only; each checked against
// the serial reference, and the first line and the JSON say which one ran.
TEST(UnitBenchComposite, TransportsCheckAndSayWhichRan) {
    const std::string dir = freshDir("bench_transports");
    struct Run {
        const char* flags;
        const char* says;
        int shared;
    };
    for (const Run& run : {Run{"", "shared=4/4 ranks on this node", 4},
                           Run{"--node-size 2", "shared=2/4 ranks on this node", 2},
                           Run{"--no-shared", "shared=off", 0}}) {
        const std::string json = dir + "/out.json";
        const RunResult r = runKdswap(4, std::string("bench composite --frames 2 --size 200x120 "
                                                     "--format rgba32f --depth --check --json ") +
                                             json + " " + run.flags);
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_NE(r.output.find(run.says), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("check ok"), std::string::npos) << r.output;
        std::ifstream in(json);
        ASSERT_TRUE(in) << json;
        nlohmann::json j;
        in >> j;
        EXPECT_EQ(j["shared"].get<int>(), run.shared) << run.flags;
        EXPECT_TRUE(j["check"]["passed"].get<bool>()) << run.flags;
    }
}

// Every blend op end to end: checked against the serial reference (max and min exactly), the
// first line and the JSON naming the op. Max and min by messages and in the shared window,
// with depth, at an odd rank count.
TEST(UnitBenchComposite, EveryOpChecksAndSaysWhichRan) {
    const std::string dir = freshDir("bench_ops");
    struct Run {
        const char* op;
        const char* flags;
    };
    for (const Run& run : {Run{"max", "--format rgba32f --depth"}, Run{"max", "--no-shared --rle"},
                           Run{"min", "--format rgba16f --node-size 2"},
                           Run{"sum", "--format rgba32f"}, Run{"sum", "--format rgba8"}}) {
        const std::string json = dir + "/out.json";
        const RunResult r =
            runKdswap(3, std::string("bench composite --frames 2 --size 160x96 --check --op ") +
                             run.op + " --json " + json + " " + run.flags);
        const std::string what = std::string(run.op) + " " + run.flags;
        ASSERT_EQ(r.status, 0) << what << "\n" << r.output;
        EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(std::string("op=") + run.op), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("check ok"), std::string::npos) << r.output;
        std::ifstream in(json);
        ASSERT_TRUE(in) << json;
        nlohmann::json j;
        in >> j;
        EXPECT_EQ(j["op"].get<std::string>(), run.op) << what;
        EXPECT_TRUE(j["check"]["passed"].get<bool>()) << what;
        if (std::string(run.op) != "sum") {
            EXPECT_EQ(j["check"]["error"].get<double>(), 0.0) << what;  // a selection: exact
        }
    }
}

TEST(BadInputBenchComposite, UnknownOpIsOneLine) {
    expectBadFlag(1, "--op mean", "--op 'mean': expected over, max, min or sum");
}

TEST(BadInputBenchComposite, NegativeNodeSizeIsOneLine) {
    expectBadFlag(2, "--node-size -1", "--node-size -1: expected 1 or more");
}

TEST(BadInputBenchComposite, UnknownFormatIsOneLine) {
    expectBadFlag(1, "--format rgb9", "--format 'rgb9'");
}

// The numeric lists go through the same parser as render's flags (src/parse.h).
TEST(BadInputBenchComposite, MalformedNumberListsAreOneLine) {
    expectBadFlag(2, "--volume-dims 64,64", "--volume-dims '64,64': expected three integers");
    expectBadFlag(2, "--volume-dims 64,64.5,64", "--volume-dims '64,64.5,64': expected three");
    expectBadFlag(2, "--camera 30,1e400", "--camera '30,1e400': expected two angles");
    expectBadFlag(2, "--camera 30,", "--camera '30,': expected two angles");
}

}  // namespace
}  // namespace kdswap::test
