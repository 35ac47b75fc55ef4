// Strokes as a brick draws them (docs/flow.md#strokes): each stroke's polyline with its share of
// the length, speed and direction at every point, widened on screen into a ribbon of triangles
// whose width and opacity grow from the tail to the head. Every brick draws the same triangles
// of the strokes that reach its pixels, in the coordinates of the whole frame, and keeps only
// the fragments whose point (on the pixel's ray at the fragment's depth) it owns: the strokes
// are cut at the bricks' faces fragment by fragment, each fragment drawn by one brick, so the
// visibility order of the composite stays exact. GL-free: node/stroke_layer.h rasterizes the
// triangles into its per-pixel fragment lists.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/box.h"
#include "src/camera.h"
#include "src/image.h"
#include "src/render_style.h"

namespace kdswap {

// One stroke, tail to head (the flow's direction), in world coordinates.
struct Stroke {
    std::vector<glm::dvec3> points;
    std::vector<float> speeds;  // |v| at each point
};

// Each stroke with its points' share of its length from the tail (0) to the head (1), speed and
// direction, thinned so that consecutive points lie at least `minSegment` apart (world units;
// the head is kept): strokes are smooth at a cell's scale, and each segment costs a ribbon.
struct StrokePoint {
    glm::dvec3 world{0.0};
    float along = 0.0f;  // 0 at the tail, 1 at the head
    float speed = 0.0f;
    glm::vec3 tangent{0.0f};  // the stroke's direction there (unit, world)
};
using StrokePiece = std::vector<StrokePoint>;
std::vector<StrokePiece> strokePieces(const std::vector<Stroke>& strokes, double minSegment);

// A triangle corner as the stroke pass draws it: clip position in the whole frame's viewport
// (y down the frame's rows, w = view depth in perspective), the view depth, premultiplied RGBA,
// and where across the ribbon it lies (−1 … 1).
struct StrokeVertex {
    float position[4];
    float depth;
    float rgba[4];
    float across;
};

// The ribbons of `pieces` seen by `camera` in a frame of width × height pixels, styled by
// `style` (`speedMax`: the speed at the top of the speed ramp): the segments whose ribbon may
// cover a pixel of `rect` at a point of `region` (world; a segment farther from it than twice
// the ribbon's reach, in the world size of a pixel at its depth, has no fragment there).
// Segments at or behind a perspective eye are left out.
std::vector<StrokeVertex> strokeRibbons(const std::vector<StrokePiece>& pieces,
                                        const CameraFrame& camera, int width, int height,
                                        const Rect& rect, const Box3d& region, const Strokes& style,
                                        float speedMax);

// The colour of a stroke point (straight RGB) and its opacity, as strokeRibbons gives them.
glm::vec4 strokeColour(const StrokePoint& p, const Strokes& style, float speedMax);
// A stroke's width (pixels) at `along`.
float strokeWidth(float along, const Strokes& style);

}  // namespace kdswap
