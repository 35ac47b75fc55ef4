// The stroke pass of a brick (docs/flow.md#strokes): the ribbons of the strokes
// (src/flow/stroke_geometry.h) rasterized into per-pixel fragment slots — a count image of the
// brick's rectangle and kSlotsPerPixel slots a pixel (view depth, premultiplied RGBA) — that the
// ray caster then merges into each ray at the fragments' depths (node/shaders/raycast.frag,
// STROKES). So a stroke inside the volume is blended where the ray reaches it, neither pasted
// over nor under, and a brick keeps only the fragments in its own k-d cell: the composite
// stays exact. Node-internal.
#pragma once

#include <GL/gl.h>

#include <vector>

#include "src/flow/stroke_geometry.h"

namespace kdswap::node {

class StrokeLayer {
  public:
    StrokeLayer();
    ~StrokeLayer();
    StrokeLayer(const StrokeLayer&) = delete;
    StrokeLayer& operator=(const StrokeLayer&) = delete;

    // The shaders' STROKE_SLOTS (ShaderVariant::defines).
    static constexpr unsigned kSlotsPerPixel = 8;

    // Clears the slots of the brick's rectangle `rect` of a W × H frame and puts the fragments
    // of `triangles` (whole-frame clip coordinates) in them with `program` (the stroke pass, its
    // uniforms set: node/shaders/stroke.frag). The frame's viewport is offset so that the
    // rectangle is the framebuffer's, and every brick rasterizes a triangle alike. Leaves the
    // count image and the slot buffer bound for the ray caster (image unit 1, buffer binding 2),
    // and the rectangle's own viewport set.
    void draw(GLuint program, const std::vector<StrokeVertex>& triangles, int W, int H,
              const Rect& rect, bool pencil);
    // Pixels of the last draw's w × h rectangle that got more fragments than their slots (a
    // read-back: for a warning, once).
    long long overflowed(int w, int h) const;

  private:
    void ensure(int w, int h);
    GLuint vao_ = 0, vbo_ = 0;
    GLuint counts_ = 0, slots_ = 0;
    int w_ = 0, h_ = 0;
};

}  // namespace kdswap::node
