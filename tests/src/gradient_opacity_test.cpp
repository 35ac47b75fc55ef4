// Gradient-magnitude opacity: the shipped presets at hand-computed points, tables from files
// (an object or a list of them, midpoint and sharpness honoured), bad files rejected with one
// line naming the file, and the lookup's clamping and linearity between entries.
#include "src/gradient_opacity.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "src/log.h"

namespace kdswap {
namespace {

constexpr int N = GradientOpacity::kTableSize;

struct TmpDir {
    explicit TmpDir(const std::string& name)
        : path(fmt(KDSWAP_TEST_TMP, "/gradient_opacity_", name, "_", ::getpid())) {
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TmpDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
    std::string file(const std::string& name, const std::string& text) const {
        std::string p = path + "/" + name;
        std::ofstream(p) << text;
        return p;
    }
    std::string path;
};

// The message of the kdswap::Error that `f` throws ("no error" when it returns).
template <typename F>
std::string errorOf(F f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST(GradientOpacity, RampPresetRisesLinearlyToOneAtTheScale) {
    const double scale = 3.2;
    const GradientOpacity g = readGradientOpacity("ramp", scale, "--gradient-opacity");
    ASSERT_EQ(static_cast<int>(g.table.size()), N);
    EXPECT_DOUBLE_EQ(g.max, scale);
    // Entry i at |∇f| = i·scale/255 holds i/255 (the float of it).
    for (int i = 0; i < N; ++i) EXPECT_NEAR(g.table[i], i / 255.0, 1e-7) << i;
    EXPECT_EQ(g.lookup(0.0), 0.0f);
    EXPECT_NEAR(g.lookup(0.25 * scale), 0.25, 1e-6);
    EXPECT_NEAR(g.lookup(0.5 * scale), 0.5, 1e-6);
    EXPECT_NEAR(g.lookup(0.9 * scale), 0.9, 1e-6);
    EXPECT_EQ(g.lookup(scale), 1.0f);
    EXPECT_EQ(g.lookup(10.0 * scale), 1.0f);  // clamped beyond the last entry
}

TEST(GradientOpacity, StepPresetIsZeroBelowAQuarterOfTheScaleAndOneAbove) {
    const double scale = 2.0;
    const GradientOpacity g = readGradientOpacity("step", scale, "--gradient-opacity");
    EXPECT_DOUBLE_EQ(g.max, scale);
    // The step at scale/4 falls between entries 63 (x = 0.247·scale) and 64 (0.251·scale).
    for (int i = 0; i < N; ++i) EXPECT_EQ(g.table[i], i <= 63 ? 0.0f : 1.0f) << i;
    EXPECT_EQ(g.lookup(0.0), 0.0f);
    EXPECT_EQ(g.lookup(63.0 / 255.0 * scale), 0.0f);
    EXPECT_EQ(g.lookup(64.0 / 255.0 * scale), 1.0f);
    EXPECT_EQ(g.lookup(0.5 * scale), 1.0f);
    EXPECT_EQ(g.lookup(5.0 * scale), 1.0f);
    // Between the two entries the texture-like lookup blends linearly.
    EXPECT_NEAR(g.lookup(63.5 / 255.0 * scale), 0.5, 1e-5);
}

TEST(GradientOpacity, PresetsNeedAPositiveScaleAndAKnownName) {
    EXPECT_NE(errorOf([] {
                  readGradientOpacity("ramp", 0.0, "--gradient-opacity");
              }).find("--gradient-opacity ramp"),
              std::string::npos);
    EXPECT_NE(errorOf([] {
                  readGradientOpacity("ramp", std::nan(""), "--gradient-opacity");
              }).find("gradient scale"),
              std::string::npos);
    const std::string msg =
        errorOf([] { readGradientOpacity("rampp", 1.0, "--gradient-opacity"); });
    EXPECT_NE(msg.find("'rampp': unknown preset; expected 'ramp', 'step' or a JSON file"),
              std::string::npos)
        << msg;
}

TEST(GradientOpacity, FilePointsBecomeTheTable) {
    const TmpDir dir("file");
    // Midpoint and sharpness on the first segment, linear on the second; |∇f| from 0.5 to 4.
    const std::string points = "[0.5, 0.1, 0.3, 0.4,  2.0, 0.8, 0.5, 0.0,  4.0, 0.6, 0.5, 0.0]";
    const std::vector<OpacityPoint> expected = {
        {0.5, 0.1, 0.3, 0.4}, {2.0, 0.8, 0.5, 0.0}, {4.0, 0.6, 0.5, 0.0}};
    for (const std::string& text :
         {"{\"Points\": " + points + "}", "[{\"Name\": \"go\", \"Points\": " + points + "}]"}) {
        const std::string path = dir.file("go.json", text);
        const GradientOpacity g =
            readGradientOpacity(path, 123.0, "--gradient-opacity");  // the scale is unused
        EXPECT_DOUBLE_EQ(g.max, 4.0);
        ASSERT_EQ(static_cast<int>(g.table.size()), N);
        for (int i = 0; i < N; ++i)
            EXPECT_EQ(g.table[i], static_cast<float>(evaluateOpacity(expected, 4.0 * i / 255.0)))
                << i;
        // Below the first point the value clamps to its opacity; the table starts at 0.
        EXPECT_NEAR(g.lookup(0.0), 0.1, 1e-7);
        EXPECT_NEAR(g.lookup(0.25), 0.1, 1e-7);
        // Linear segment 2 → 4 from 0.8 to 0.6: at 3, 0.7 (3 = entry 191.25: linear between
        // entries that are themselves on the line).
        EXPECT_NEAR(g.lookup(3.0), 0.7, 1e-6);
        EXPECT_NEAR(g.lookup(4.0), 0.6, 1e-7);
        EXPECT_NEAR(g.lookup(40.0), 0.6, 1e-7);
    }
}

TEST(GradientOpacity, PointsEndingAtZeroSpanAUnitRange) {
    const GradientOpacity g = makeGradientOpacity({{0.0, 0.4, 0.5, 0.0}});
    EXPECT_DOUBLE_EQ(g.max, 1.0);
    for (int i = 0; i < N; ++i) EXPECT_EQ(g.table[i], 0.4f);
}

TEST(GradientOpacity, BadFilesNameTheFile) {
    const TmpDir dir("bad");
    const std::pair<const char*, const char*> cases[] = {
        {"{\"Pts\": [0, 0, 0.5, 0]}", "Points: missing"},
        {"{\"Points\": [-1, 0, 0.5, 0, 1, 1, 0.5, 0]}", "|gradient| -1 is negative"},
        {"{\"Points\": [0, 0, 0.5", "malformed JSON"},
        {"{\"Points\": [0, 0, 0.5]}", "multiple of 4"},
        {"{\"Points\": [0, 1.5, 0.5, 0]}", "opacity = 1.5 outside [0, 1]"},
        {"{\"Points\": [1, 0, 0.5, 0, 0.5, 1, 0.5, 0]}", "expected non-decreasing x"},
        {"[]", "expected an object with \"Points\""},
        {"7", "expected an object with \"Points\""},
    };
    int n = 0;
    for (const auto& [text, needle] : cases) {
        const std::string path = dir.file(fmt("bad", n++, ".json"), text);
        const std::string msg =
            errorOf([&] { readGradientOpacity(path, 1.0, "--gradient-opacity"); });
        EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << "must start with the file: " << msg;
        EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n  for " << text;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    }
    const std::string missing = dir.path + "/missing.json";
    const std::string msg =
        errorOf([&] { readGradientOpacity(missing, 1.0, "--gradient-opacity"); });
    EXPECT_NE(msg.find(missing + ": cannot read"), std::string::npos) << msg;
}

TEST(GradientOpacity, LookupIsLinearBetweenEntriesAndClampedAtTheEnds) {
    GradientOpacity g;
    g.max = 2.5;
    g.table.resize(N);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (float& v : g.table) v = unit(rng);
    const double step = g.max / (N - 1);
    for (int i = 0; i < N; ++i) EXPECT_EQ(g.lookup(i * step), g.table[i]) << i;
    // Linear inside each interval: value at fraction f of the way from entry i to i + 1.
    std::uniform_real_distribution<double> frac(0.0, 1.0);
    for (int k = 0; k < 2000; ++k) {
        const int i = k % (N - 1);
        const double f = frac(rng);
        const double want = g.table[i] * (1.0 - f) + g.table[i + 1] * f;
        EXPECT_NEAR(g.lookup((i + f) * step), want, 4e-7) << i << " + " << f;
    }
    EXPECT_EQ(g.lookup(-1.0), g.table.front());
    EXPECT_EQ(g.lookup(-1e30), g.table.front());
    EXPECT_EQ(g.lookup(g.max * 1.0001), g.table.back());
    EXPECT_EQ(g.lookup(1e30), g.table.back());
}

}  // namespace
}  // namespace kdswap
