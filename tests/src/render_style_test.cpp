// The names of the render methods, classifications, projections and shading models: every
// name parses back to its value, and a bad name gives one line naming the flag or field, the
// name given and every accepted name.
#include "src/render_style.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/log.h"

namespace kdswap {
namespace {

template <typename F>
std::string errorOf(F f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST(RenderStyle, NamesRoundTrip) {
    const std::vector<std::pair<RenderMethod, std::string>> methods = {
        {RenderMethod::Raycast, "raycast"}, {RenderMethod::Slice, "slice"}};
    for (const auto& [m, name] : methods) {
        EXPECT_EQ(methodName(m), name);
        EXPECT_EQ(parseMethod(name, "--method"), m);
    }
    const std::vector<std::pair<Classification, std::string>> classes = {
        {Classification::Post, "post"}, {Classification::Pre, "pre"}};
    for (const auto& [c, name] : classes) {
        EXPECT_EQ(classificationName(c), name);
        EXPECT_EQ(parseClassification(name, "--classification"), c);
    }
    const std::vector<std::pair<Projection, std::string>> projections = {
        {Projection::Composite, "composite"},
        {Projection::Mip, "mip"},
        {Projection::Minip, "minip"},
        {Projection::Average, "average"}};
    for (const auto& [p, name] : projections) {
        EXPECT_EQ(projectionName(p), name);
        EXPECT_EQ(parseProjection(name, "--projection"), p);
    }
    const std::vector<std::pair<Shading, std::string>> shadings = {
        {Shading::None, "none"}, {Shading::Phong, "phong"}, {Shading::Gooch, "gooch"}};
    for (const auto& [s, name] : shadings) {
        EXPECT_EQ(shadingName(s), name);
        EXPECT_EQ(parseShading(name, "--shading"), s);
    }
}

TEST(RenderStyle, BadNamesListTheAcceptedOnes) {
    const std::pair<std::string, std::string> cases[] = {
        {errorOf([] { parseMethod("bogus", "--method"); }),
         "--method 'bogus': expected 'raycast' or 'slice'"},
        {errorOf([] { parseClassification("x", "scene.json: render.classification"); }),
         "scene.json: render.classification 'x': expected 'post' or 'pre'"},
        {errorOf([] { parseProjection("MIP", "--projection"); }),  // names are case-sensitive
         "--projection 'MIP': expected 'composite', 'mip', 'minip' or 'average'"},
        {errorOf([] { parseShading("", "--shading"); }),
         "--shading '': expected 'none', 'phong' or 'gooch'"},
    };
    for (const auto& [got, want] : cases) {
        EXPECT_EQ(got, want);
        EXPECT_EQ(got.find('\n'), std::string::npos);
    }
}

TEST(RenderStyle, OutOfRangeValuesHaveNoName) {
    EXPECT_STREQ(methodName(static_cast<RenderMethod>(7)), "?");
    EXPECT_STREQ(projectionName(static_cast<Projection>(-1)), "?");
}

TEST(RenderStyle, DefaultsAreTheDocumentedOnes) {
    const VolumeStyle s;
    EXPECT_EQ(s.projection, Projection::Composite);
    EXPECT_EQ(s.shading, Shading::None);
    EXPECT_FALSE(s.needsGradient());
    VolumeStyle lit = s;
    lit.shading = Shading::Phong;
    EXPECT_TRUE(lit.needsGradient());
    lit.projection = Projection::Mip;  // projections look at values only
    EXPECT_FALSE(lit.needsGradient());
    VolumeStyle iso;
    iso.isoCount = 1;
    EXPECT_TRUE(iso.needsGradient());
    const Clipping c;
    EXPECT_FALSE(c.active());
    Clipping box = c;
    box.box = true;
    EXPECT_TRUE(box.active());
}

}  // namespace
}  // namespace kdswap
