// The per-point styles of the CPU reference renderer (src/reference_render.cpp), as
// docs/styles.md defines them, in double precision. Written apart from the shaders on purpose.
// Internal to the reference.
#pragma once

#include <glm/glm.hpp>

#include "src/render_style.h"

namespace kdswap::reference {

// Lit colour of straight colour `c` with unit normal `n` (valid when `hasNormal`) in the
// lighting of `style`, seen along −view: two-sided (n faces the viewer), Blinn–Phong or Gooch,
// clamped to [0, 1].
glm::dvec3 shade(const VolumeStyle& style, Shading shading, const glm::dvec3& c, bool hasNormal,
                 glm::dvec3 n, const glm::dvec3& view);

// Shading and silhouettes of straight colour c with field gradient g (world units; no normal at
// or below epsilon).
glm::dvec3 styledColour(const VolumeStyle& style, const glm::dvec3& c, const glm::dvec3& g,
                        double epsilon, const glm::dvec3& view);

// The lit colour of a surface (an isosurface crossing, a cap) with outward normal `normal`
// (any length; none when zero).
glm::dvec3 litSurface(const VolumeStyle& style, const glm::dvec3& c, const glm::dvec3& normal,
                      const glm::dvec3& view, Shading shading);

// The shading of a style's isosurfaces: its own, Phong when it has none.
inline Shading surfaceShading(const VolumeStyle& style) {
    return style.shading == Shading::None ? Shading::Phong : style.shading;
}

// The opacity α' of a step of `style` whose classified opacity is α (docs/styles.md, "The
// samples"), `exponent` the step's length over the opacity unit distance (of an integrated
// segment: its share of one).
double stepOpacity(const VolumeStyle& style, double alpha, double exponent);

// Depth cueing at view depth t.
void depthCue(const DepthCue& cue, double t, glm::dvec3* colour, double* alpha);

}  // namespace kdswap::reference
