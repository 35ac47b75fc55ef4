// Strokes' geometry: thinned to segments of a length but for their ends, their share of the
// length from tail to head, and ribbons whose width and opacity grow to the head, culled to the
// pixels and the region of a brick.
#include "src/flow/stroke_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kdswap {
namespace {

Stroke straight(int points, double step) {
    Stroke s;
    for (int i = 0; i < points; ++i) {
        s.points.emplace_back(-0.5 + i * step, 0.1, 0.0);
        s.speeds.push_back(1.0f + 0.01f * i);
    }
    return s;
}

CameraFrame lookingDownZ() {
    CameraFrame c;
    c.eye = {0.0, 0.0, 4.0};
    c.forward = {0.0, 0.0, -1.0};
    c.right = {1.0, 0.0, 0.0};
    c.up = {0.0, 1.0, 0.0};
    c.halfWidth = c.halfHeight = 0.5;
    return c;
}

TEST(StrokeGeometry, PiecesKeepBothEndsAndTheirShareOfTheLength) {
    const auto pieces = strokePieces({straight(101, 0.01)}, 0.045);
    ASSERT_EQ(pieces.size(), 1u);
    const StrokePiece& p = pieces[0];
    ASSERT_EQ(p.size(), 21u);  // every fifth point of 101
    EXPECT_EQ(p.front().world, glm::dvec3(-0.5, 0.1, 0.0));
    EXPECT_NEAR(p.back().world.x, 0.5, 1e-12);
    EXPECT_FLOAT_EQ(p.front().along, 0.0f);
    EXPECT_FLOAT_EQ(p.back().along, 1.0f);
    for (std::size_t i = 1; i < p.size(); ++i) EXPECT_GT(p[i].along, p[i - 1].along);
    EXPECT_NEAR(p[10].along, 0.5f, 1e-6f);
    EXPECT_FLOAT_EQ(p.back().speed, 2.0f);
    EXPECT_NEAR(p[3].tangent.x, 1.0f, 1e-6f);
}

TEST(StrokeGeometry, RibbonsWidenAndBrightenToTheHead) {
    const auto pieces = strokePieces({straight(101, 0.01)}, 0.045);
    Strokes style;
    style.width = 4.0f;
    style.opacity = 1.0f;
    style.colourMode = StrokeColour::Fixed;
    style.colour = {1.0f, 0.0f, 0.0f};
    const Rect all{0, 0, 200, 200};
    const Box3d everywhere{glm::dvec3(-10.0), glm::dvec3(10.0)};
    const auto tris = strokeRibbons(pieces, lookingDownZ(), 200, 200, all, everywhere, style, 2.0f);
    // The stroke, 1 unit long at depth 4 in a view 4 units wide there, is 50 pixels on screen.
    ASSERT_FALSE(tris.empty());
    EXPECT_EQ(tris.size() % 6, 0u);
    // Widths in pixels at the tail and the head: the corners across the first segment's start
    // (a quad's corners 0, 1) and the last one's end (corners 2, 3: the quad's third and sixth
    // vertices).
    const auto pixelY = [](const StrokeVertex& v) {
        return (v.position[1] / v.position[3] + 1) * 100;
    };
    EXPECT_NEAR(std::fabs(pixelY(tris[1]) - pixelY(tris[0])), 0.35 * 4.0, 1e-3);
    EXPECT_NEAR(std::fabs(pixelY(tris[tris.size() - 1]) - pixelY(tris[tris.size() - 4])), 4.0,
                1e-3);
    EXPECT_NEAR(tris[0].rgba[3], 0.15f, 1e-6f);  // the tail fades
    EXPECT_NEAR(tris.back().rgba[3], 1.0f, 1e-6f);
    EXPECT_NEAR(tris.back().rgba[0], 1.0f, 1e-6f);  // premultiplied red
    EXPECT_NEAR(tris[0].rgba[0], 0.15f, 1e-6f);
    EXPECT_FLOAT_EQ(tris[0].depth, 4.0f);
    // Culling: a rectangle away from the stroke, or a region away from it, gets nothing.
    EXPECT_TRUE(strokeRibbons(pieces, lookingDownZ(), 200, 200, Rect{0, 0, 200, 40}, everywhere,
                              style, 2.0f)
                    .empty());
    const Box3d far{glm::dvec3(-10.0, 0.5, -10.0), glm::dvec3(10.0, 10.0, 10.0)};
    EXPECT_TRUE(strokeRibbons(pieces, lookingDownZ(), 200, 200, all, far, style, 2.0f).empty());
    const Box3d half{glm::dvec3(0.0, -10.0, -10.0), glm::dvec3(10.0, 10.0, 10.0)};
    const auto right = strokeRibbons(pieces, lookingDownZ(), 200, 200, all, half, style, 2.0f);
    EXPECT_LT(right.size(), tris.size());
    EXPECT_GT(right.size(), tris.size() / 3);
}

TEST(StrokeGeometry, ColourModes) {
    StrokePoint p;
    p.speed = 1.0f;
    p.along = 1.0f;
    p.tangent = {0.0f, -1.0f, 0.0f};
    Strokes s;
    s.colourMode = StrokeColour::Direction;
    EXPECT_EQ(glm::vec3(strokeColour(p, s, 2.0f)), glm::vec3(0.0f, 1.0f, 0.0f));
    s.colourMode = StrokeColour::Speed;
    const glm::vec4 slow = strokeColour(p, s, 4.0f), fast = strokeColour(p, s, 1.0f);
    EXPECT_GT(fast.g + fast.r, slow.g + slow.r) << "the ramp brightens with the speed";
    s.colourMode = StrokeColour::Pencil;
    const glm::vec4 grey = strokeColour(p, s, 1.0f);
    EXPECT_NEAR(grey.r, grey.g, 1e-6f);
    EXPECT_LT(grey.r, 0.3f);
}

}  // namespace
}  // namespace kdswap
