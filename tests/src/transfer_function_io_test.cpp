// ParaView presets become tables that match hand-computed points: linear segments, the
// midpoint and sharpness of vtkPiecewiseFunction, colour-space interpolation checked against
// independent references (CIE L* = 50 grey, Moreland's cool-to-warm white, HSV's short way
// round); every validation error names the file and field; the shipped presets parse and show
// what they promise; maxOpacity agrees with brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "src/log.h"
#include "src/transfer_function.h"

namespace kdswap {
namespace {

constexpr int N = TransferFunction::kTableSize;

TransferFunction fromJson(const std::string& json) {
    return TransferFunction(parseTransferFunction(json, "test.json"));
}

// With the table range [0, N − 1], entry i sits exactly at value i.
constexpr const char* kFullRangeOpacity = "[0, 1, 0.5, 0, 1023, 1, 0.5, 0]";

TEST(TransferFunctionIo, LinearSegmentsMatchHandComputedPoints) {
    const TransferFunction tf = fromJson(R"({
        "Name": "linear",
        "RGBPoints": [0, 0, 0, 0,  1023, 1, 0.5, 0.25],
        "Points": [0, 0, 0.5, 0,  400, 0.8, 0.5, 0,  1023, 0.2, 0.5, 0]})");
    ASSERT_EQ(tf.rangeMin(), 0.0);
    ASSERT_EQ(tf.rangeMax(), 1023.0);
    const float eps = 1e-6f;
    for (int i = 0; i < N; ++i) {
        const glm::vec4 t = tf.table()[i];
        const double f = i / 1023.0;
        EXPECT_NEAR(t.r, f, eps) << i;
        EXPECT_NEAR(t.g, 0.5 * f, eps) << i;
        EXPECT_NEAR(t.b, 0.25 * f, eps) << i;
        const double a = i <= 400 ? 0.8 * i / 400.0 : 0.8 + (i - 400) / 623.0 * (0.2 - 0.8);
        EXPECT_NEAR(t.a, a, eps) << i;
    }
    // lookup interpolates between entries and clamps outside the range.
    EXPECT_NEAR(tf.lookup(200.5).a, 0.8 * 200.5 / 400.0, eps);
    EXPECT_EQ(tf.lookup(-5.0), tf.table().front());
    EXPECT_EQ(tf.lookup(5000.0), tf.table().back());
}

TEST(TransferFunctionIo, MidpointMovesTheHalfwayValue) {
    // Segment 100 → 500 from 0.2 to 1.0 with midpoint 0.25, sharpness 0: the halfway value
    // 0.6 is reached at 25 % of the segment (x = 200); either side is linear in the remapped s:
    // x = 150 (12.5 %) → s = 0.5·0.125/0.25 = 0.25; x = 350 (62.5 %) → 0.5 + 0.5·0.375/0.75.
    const TransferFunction tf = fromJson(R"({
        "RGBPoints": [0, 1, 1, 1,  1023, 1, 1, 1],
        "Points": [0, 0.2, 0.5, 0,  100, 0.2, 0.25, 0,  500, 1.0, 0.5, 0,  1023, 1.0, 0.5, 0]})");
    const float eps = 1e-6f;
    EXPECT_NEAR(tf.table()[200].a, 0.2 + (1.0 - 0.2) / 2, eps);
    EXPECT_NEAR(tf.table()[150].a, 0.2 + 0.8 * 0.25, eps);
    EXPECT_NEAR(tf.table()[350].a, 0.2 + 0.8 * 0.75, eps);
    EXPECT_NEAR(tf.table()[100].a, 0.2, eps);
    EXPECT_NEAR(tf.table()[500].a, 1.0, eps);
}

TEST(TransferFunctionIo, SharpnessOneIsAStepAtTheMidpoint) {
    // Segment 500 → 900 with sharpness 1: y1 below the midpoint, y2 from it on.
    for (const double m : {0.5, 0.25}) {
        const TransferFunction tf = fromJson(fmt(R"({
            "RGBPoints": [0, 1, 1, 1,  1023, 1, 1, 1],
            "Points": [0, 0.1, 0.5, 0,  500, 0.1, )",
                                                 m, R"(, 1,  900, 0.9, 0.5, 0,
                       1023, 0.9, 0.5, 0]})"));
        const int step = 500 + static_cast<int>(400 * m);
        for (int i = 500; i <= 900; ++i)
            EXPECT_FLOAT_EQ(tf.table()[i].a, i < step ? 0.1f : 0.9f) << "m=" << m << " x=" << i;
    }
}

TEST(TransferFunctionIo, IntermediateSharpnessPassesTheMidpointAndStaysInRange) {
    // For any sharpness the Hermite curve gives (y1 + y2)/2 at s = 0.5 (h1 = h2 = 1/2,
    // h3 = −h4), rises monotonically and stays within [y1, y2].
    for (const double sharp : {0.2, 0.5, 0.8}) {
        const TransferFunction tf =
            fromJson(fmt(R"({
            "RGBPoints": [0, 1, 1, 1,  1023, 1, 1, 1],
            "Points": [0, 0.1, 0.5, )",
                         sharp, R"(,  1000, 0.9, 0.5, 0,  1023, 0.9, 0.5, 0]})"));
        EXPECT_NEAR(tf.table()[500].a, 0.5, 1e-6) << sharp;
        for (int i = 1; i <= 1000; ++i) {
            EXPECT_GE(tf.table()[i].a, tf.table()[i - 1].a) << sharp << " " << i;
            EXPECT_LE(tf.table()[i].a, 0.9f);
            EXPECT_GE(tf.table()[i].a, 0.1f);
        }
        // Sharper curves are flatter near the ends than the linear ramp.
        EXPECT_LT(tf.table()[100].a, 0.1 + 0.8 * 0.1) << sharp;
    }
}

// sRGB encoding of a linear value (IEC 61966-2-1), for references computed independently.
double srgbEncode(double v) {
    return v > 0.0031308 ? 1.055 * std::pow(v, 1 / 2.4) - 0.055 : 12.92 * v;
}

TEST(TransferFunctionIo, LabEndpointsExactAndMidpointIsLStar50) {
    const TransferFunction tf = fromJson(fmt(R"({"ColorSpace": "Lab",
        "RGBPoints": [0, 0, 0, 0,  1022, 1, 1, 1], "Points": )",
                                             kFullRangeOpacity, "}"));
    EXPECT_EQ(glm::vec3(tf.table()[0]), glm::vec3(0.0f));
    EXPECT_EQ(glm::vec3(tf.table()[1022]), glm::vec3(1.0f));
    // Halfway in Lab from black (L* 0) to white (L* 100) is L* = 50, a* = b* = 0: the grey of
    // relative luminance Y = ((50 + 16)/116)^3.
    const double grey = srgbEncode(std::pow(66.0 / 116.0, 3.0));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(tf.table()[511][k], grey, 2e-3) << k;

    const TransferFunction coloured = fromJson(fmt(R"({"ColorSpace": "Lab",
        "RGBPoints": [0, 0.1, 0.7, 0.3,  511, 0.9, 0.2, 0.6,  1023, 0.3, 0.3, 0.95],
        "Points": )",
                                                   kFullRangeOpacity, "}"));
    EXPECT_EQ(glm::vec3(coloured.table()[0]), glm::vec3(0.1f, 0.7f, 0.3f));
    EXPECT_EQ(glm::vec3(coloured.table()[511]), glm::vec3(0.9f, 0.2f, 0.6f));
    EXPECT_EQ(glm::vec3(coloured.table()[1023]), glm::vec3(0.3f, 0.3f, 0.95f));
}

TEST(TransferFunctionIo, DivergingEndpointsExactAndCoolToWarmPassesWhite) {
    // ParaView's "Cool to Warm" (Moreland 2009). Its published table has (221, 221, 221) at
    // the middle; VTK's white is Msh M = 88, i.e. L* = 88 grey. Both within one 8-bit step.
    const TransferFunction tf = fromJson(fmt(R"([{"ColorSpace": "Diverging", "Name": "c2w",
        "NanColor": [1, 1, 0],
        "RGBPoints": [0, 0.23137254902, 0.298039215686, 0.752941176471,
                      1022, 0.705882352941, 0.0156862745098, 0.149019607843],
        "Points": )",
                                             kFullRangeOpacity, "}]"));
    // The table is float: the parsed doubles rounded once.
    const glm::vec3 cool(glm::dvec3(0.23137254902, 0.298039215686, 0.752941176471));
    const glm::vec3 warm(glm::dvec3(0.705882352941, 0.0156862745098, 0.149019607843));
    EXPECT_EQ(glm::vec3(tf.table()[0]), cool);
    EXPECT_EQ(glm::vec3(tf.table()[1022]), warm);
    const double white88 = srgbEncode(std::pow((88.0 + 16.0) / 116.0, 3.0));
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(tf.table()[511][k], 221.0 / 255.0, 1.0 / 255.0) << k;
        EXPECT_NEAR(tf.table()[511][k], white88, 2e-3) << k;
    }
    // Blue side stays bluish, red side reddish.
    EXPECT_GT(tf.table()[255].b, tf.table()[255].r);
    EXPECT_GT(tf.table()[767].r, tf.table()[767].b);
}

TEST(TransferFunctionIo, HsvTakesTheShortWayRound) {
    // Red (h 0) to blue (h 2/3): the short way is through magenta (h 5/6), not green.
    const TransferFunction tf = fromJson(fmt(R"({"ColorSpace": "HSV",
        "RGBPoints": [0, 1, 0, 0,  1022, 0, 0, 1], "Points": )",
                                             kFullRangeOpacity, "}"));
    const glm::vec3 mid(tf.table()[511]);
    EXPECT_NEAR(mid.r, 1.0f, 1e-6f);
    EXPECT_NEAR(mid.g, 0.0f, 1e-6f);
    EXPECT_NEAR(mid.b, 1.0f, 1e-6f);
    for (int i = 0; i <= 1022; ++i) EXPECT_LT(tf.table()[i].g, 1e-6f) << i;
}

TEST(TransferFunctionIo, RangeIsTheUnionAndDefaultsRampOpacity) {
    const TransferFunction both = fromJson(R"({"RGBPoints": [10, 0, 0, 0,  20, 1, 1, 1],
                                               "Points": [0, 0, 0.5, 0,  15, 1, 0.5, 0]})");
    EXPECT_EQ(both.rangeMin(), 0.0);
    EXPECT_EQ(both.rangeMax(), 20.0);
    EXPECT_EQ(both.table().front(), glm::vec4(0.0f));  // colour clamps to its first node
    EXPECT_EQ(both.table().back(), glm::vec4(1.0f));   // opacity clamps to its last node

    // No Points: opacity ramps 0 → 1 over the colour range.
    const TransferFunction ramp = fromJson(R"({"RGBPoints": [-2, 0, 0, 0,  2, 1, 1, 1]})");
    for (int i = 0; i < N; ++i) EXPECT_NEAR(ramp.table()[i].a, i / 1023.0, 1e-6) << i;

    // A single point: the range is widened, never empty.
    const TransferFunction single = fromJson(R"({"RGBPoints": [5, 0.5, 0.5, 0.5]})");
    EXPECT_LT(single.rangeMin(), single.rangeMax());
    EXPECT_EQ(glm::vec3(single.table()[N / 2]), glm::vec3(0.5f));
}

TEST(TransferFunctionIo, ValidationErrorsNameTheFileAndField) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"RGBPoints": [0, 0, 0)", "test.json: malformed JSON: parse error at line 1"},
        {"42", "test.json: expected a preset object or a list of preset objects"},
        {"[]", "test.json: expected a non-empty list"},
        {"[3]", "test.json: [0]: expected a preset object"},
        {"{}", "test.json: RGBPoints: missing"},
        {R"({"RGBPoints": "red"})", "test.json: RGBPoints: expected an array of numbers"},
        {R"({"RGBPoints": [0, 0, 0]})",
         "test.json: RGBPoints: expected [x, r, g, b, ...] with a multiple of 4"},
        {R"({"RGBPoints": []})", "at least one point"},
        {R"({"RGBPoints": [0, "a", 0, 0]})",
         "test.json: RGBPoints[1]: expected a number, got string"},
        {R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1, 0.5, 0, 0, 0]})",
         "test.json: RGBPoints point 2: x = 0.5 is below the previous point's x = 1"},
        {R"({"RGBPoints": [0, 0, 0, 0, 1, 0, 1.5, 0]})",
         "test.json: RGBPoints point 1: g = 1.5 outside [0, 1]"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 0, 0.5]})",
         "test.json: Points: expected [x, opacity, midpoint, sharpness, ...] with a multiple of 4"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 0, 0.5, 0, -1, 0, 0.5, 0]})",
         "test.json: Points point 1: x = -1 is below"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, -0.1, 0.5, 0]})",
         "test.json: Points point 0: opacity = -0.1 outside [0, 1]"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 0, 1.2, 0]})",
         "test.json: Points point 0: midpoint = 1.2 outside [0, 1]"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, 0, 0.5, 2]})",
         "test.json: Points point 0: sharpness = 2 outside [0, 1]"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Points": [0, null, 0.5, 0]})",
         "test.json: Points[1]: expected a number, got null"},
        {R"({"RGBPoints": [0, 0, 0, 0], "ColorSpace": "XYZ"})",
         "test.json: ColorSpace: unknown \"XYZ\"; expected RGB, Lab, HSV or Diverging"},
        {R"({"RGBPoints": [0, 0, 0, 0], "Name": 3})", "test.json: Name: expected a string"},
    };
    for (const auto& [json, expected] : cases) {
        try {
            parseTransferFunction(json, "test.json");
            ADD_FAILURE() << "no error for " << json;
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(expected), std::string::npos) << msg << "\n  for " << json;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
        }
    }
    try {
        readTransferFunction("/nonexistent/tf.json");
        ADD_FAILURE() << "no error for a missing file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/tf.json: cannot read"),
                  std::string::npos)
            << e.what();
    }
}

TEST(TransferFunctionIo, ShippedPresetsParseAndShowWhatTheyPromise) {
    const TransferFunctionSpec mriSpec =
        readTransferFunction(KDSWAP_SOURCE_DIR "/presets/mri.json");
    EXPECT_FALSE(mriSpec.name.empty());
    const TransferFunction mri(mriSpec);
    EXPECT_EQ(mri.lookup(10).a, 0.0f);  // air
    const glm::vec4 skin = mri.lookup(50);
    EXPECT_GT(skin.a, 0.0f);
    EXPECT_LT(skin.a, 0.1f);
    EXPECT_GT(skin.r, skin.g);  // skin colour: r > g > b
    EXPECT_GT(skin.g, skin.b);
    const glm::vec4 white = mri.lookup(110);  // white matter: bright and the most opaque
    EXPECT_GT(white.a, 0.1f);
    EXPECT_GT(std::min({white.r, white.g, white.b}), 0.85f);
    EXPECT_NEAR(mri.maxOpacity(0, 255), white.a, 1e-6);
    EXPECT_LT(mri.lookup(80).a, skin.a);  // grey matter: nearly clear, the brain shows
    EXPECT_EQ(mri.lookup(200).a, 0.0f);   // scalp fat: clear, or it would hide the brain

    const TransferFunctionSpec ctSpec = readTransferFunction(KDSWAP_SOURCE_DIR "/presets/ct.json");
    EXPECT_FALSE(ctSpec.name.empty());
    const TransferFunction ct(ctSpec);
    EXPECT_EQ(ct.lookup(-1000).a, 0.0f);  // air
    EXPECT_LT(ct.lookup(-100).a, 0.05f);  // fat
    const glm::vec4 soft = ct.lookup(40);
    EXPECT_GT(soft.a, 0.0f);
    EXPECT_LT(soft.a, 0.1f);
    const glm::vec4 bone = ct.lookup(1000);
    EXPECT_GT(bone.a, 0.9f);
    EXPECT_GT(std::min({bone.r, bone.g, bone.b}), 0.95f);
}

TEST(TransferFunctionIo, MaxOpacityMatchesBruteForce) {
    const TransferFunction tf(readTransferFunction(KDSWAP_SOURCE_DIR "/presets/ct.json"));
    std::mt19937 rng(7);
    const double lo = tf.rangeMin(), hi = tf.rangeMax();
    const double span = hi - lo;
    std::uniform_real_distribution<double> u(lo - 0.1 * span, hi + 0.1 * span);
    for (int trial = 0; trial < 2000; ++trial) {
        double a = u(rng), b = u(rng);
        if (trial % 4 == 0) b = a + (b - a) * 1e-3;  // many short ranges too
        if (a > b) std::swap(a, b);
        // Brute force: the entries whose interpolation intervals touch [a, b].
        const double sa = (a - lo) / span * (N - 1), sb = (b - lo) / span * (N - 1);
        const int first = std::clamp(static_cast<int>(std::floor(sa)), 0, N - 1);
        const int last = std::clamp(static_cast<int>(std::ceil(sb)), 0, N - 1);
        float expect = 0.0f;
        for (int i = first; i <= last; ++i) expect = std::max(expect, tf.table()[i].a);
        ASSERT_EQ(tf.maxOpacity(a, b), expect) << "[" << a << ", " << b << "]";
        ASSERT_EQ(tf.maxOpacity(b, a), expect);
        // And it bounds what lookup can return anywhere in the range, up to lookup's float
        // rounding: a·(1 − f) + b·f costs three roundings of relative 2^-24 each.
        const float bound = expect + 3.0f * std::ldexp(expect, -24);
        for (int k = 0; k <= 8; ++k) ASSERT_LE(tf.lookup(a + (b - a) * k / 8.0).a, bound);
    }
}

}  // namespace
}  // namespace kdswap
