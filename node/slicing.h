// The CPU half of slice-based rendering, with no GL: the brick's screen rectangle and the
// slice polygons. The global slicing planes are the view depths t_k = k·Δs (k integer), the
// same on every rank. Each polygon is a plane cut through the brick's owned region grown by a
// quarter voxel — only coverage: the fragment shader recomputes every sample point from the
// pixel centre and decides ownership itself, so the polygons just have to cover every pixel
// whose ray meets the owned region on that plane.
#pragma once

#include <vector>

#include "src/box.h"
#include "src/camera.h"
#include "src/image.h"

namespace kdswap::node {

// One vertex of a slice triangle. `position` is in clip coordinates of the rectangle's
// viewport, whose row j is frame row rect.y0 + j (y runs down the image); the rest is the same for
// every vertex of a slice (flat): the plane's view depth and the affine map from image-plane ndc to
// continuous index coordinates on that plane, q = base + ndc.x·dx + ndc.y·dy, computed in double
// and rounded once — identical on every rank for a given k, so that ownership tests agree bit for
// bit across bricks.
struct SliceVertex {
    float position[2];
    float depth;
    float base[3];
    float dx[3];
    float dy[3];
};

// How index space sits in the world: world = origin + index·spacing.
struct IndexFrame {
    glm::dvec3 origin{0.0};
    glm::dvec3 spacing{1.0};
};

// The world box of a continuous index box (either sign of spacing).
Box3d worldFromIndex(const IndexFrame& index, const Box3d& indexBox);

// Pixels whose rays can meet `world`: the bounding rectangle of its projected corners, grown
// by one pixel and clamped to the frame; the whole frame when a corner is at or behind the
// eye plane of a perspective camera; empty when off screen.
Rect screenRect(const CameraFrame& frame, const Box3d& world, int width, int height);

// Triangles of the slices through `ownedIndex` (grown by ¼ voxel), back to front, clipped to
// `rect` (plus a pixel of margin), for a `width`×`height` frame and plane spacing `ds`.
// Perspective cameras only get planes with t > 0.
std::vector<SliceVertex> sliceTriangles(const CameraFrame& frame, const IndexFrame& index,
                                        const Box3d& ownedIndex, double ds, int width, int height,
                                        const Rect& rect);

}  // namespace kdswap::node
