// How a volume is drawn: the render method, the classification, the projection and the
// illustrative styles (lighting, Gooch tone shading, silhouettes, gradient-magnitude opacity,
// depth cueing, isosurfaces) and the clipping of the scene. Plain, trivially copyable structs:
// they travel inside RenderParams every frame. The per-sample model they define is written out
// once, in docs/styles.md; src/reference_render.cpp implements it on the CPU and
// node/shaders/*.glsl on the GPU.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <type_traits>

#include "src/box.h"

namespace kdswap {

// Ray casting in the fragment shader (front to back, early termination, empty-space leaps),
// or 3D-texture slicing (view-aligned planes blended back to front).
enum class RenderMethod : int { Raycast = 0, Slice = 1 };
// Post: interpolate, then classify each sample. Pre: classify each segment between two
// samples from a table over (front value, back value), pre-integrated for the step.
enum class Classification : int { Post = 0, Pre = 1 };
// Composite: emission–absorption. Mip/Minip: the largest/smallest value along the ray,
// classified by the transfer function. Average: the mean value along the ray, classified.
enum class Projection : int { Composite = 0, Mip = 1, Minip = 2, Average = 3 };
enum class Shading : int { None = 0, Phong = 1, Gooch = 2 };

// Volumes a scene may fuse; the brick textures of all of them share one grid
// (src/scene_grid.h).
constexpr int kMaxVolumes = 4;

// How the classified samples of several volumes at one point become one (docs/fusion.md):
//   alternate  sample k along each ray takes volume k mod M (global k: rank-invariant), its
//              opacity corrected for a step of M·Δs;
//   intermix   opacity-weighted colour Σα_i·C_i/Σα_i, opacity 1 − Π(1 − α_i);
//   weight     as intermix, each volume's opacity first scaled by its weight map of another
//              volume's value (VolumeLayer::weightBy);
//   channels   as intermix, volume i emitting only in colour channel i (R, G, B) with the
//              brightness of its transfer function's colour;
//   priority   the volume with the highest classified opacity at the sample.
enum class Fusion : int { Alternate = 0, Intermix = 1, Weight = 2, Channels = 3, Priority = 4 };

const char* methodName(RenderMethod m);            // "raycast", "slice"
const char* classificationName(Classification c);  // "post", "pre"
const char* projectionName(Projection p);          // "composite", "mip", "minip", "average"
const char* shadingName(Shading s);                // "none", "phong", "gooch"
const char* fusionName(Fusion f);  // "alternate", "intermix", "weight", "channels", "priority"
// Parse a name; throw kdswap::Error naming `what` and the accepted names otherwise.
RenderMethod parseMethod(const std::string& name, const std::string& what);
Classification parseClassification(const std::string& name, const std::string& what);
Projection parseProjection(const std::string& name, const std::string& what);
Shading parseShading(const std::string& name, const std::string& what);
Fusion parseFusion(const std::string& name, const std::string& what);

// Blinn–Phong terms; also the highlight of Gooch shading and the lighting of isosurfaces and
// caps. Colour = C·(ambient + diffuse·max(n·L, 0)) + specular·max(n·H, 0)^shininess.
struct Lighting {
    float ambient = 0.25f;
    float diffuse = 0.75f;
    float specular = 0.3f;
    float shininess = 24.0f;
    // A headlight sits at the eye (VTK's headlight): L = V, the direction back along each ray,
    // so H = V too; otherwise the light comes from the world direction `direction` (towards
    // the light).
    bool headlight = true;
    glm::vec3 direction{0.0f, 0.0f, 1.0f};
};

// Gooch tone shading: w = (1 + n·L)/2, colour = w·(warm + β·C) + (1 − w)·(cool + α·C).
struct GoochTone {
    glm::vec3 cool{0.0f, 0.0f, 0.55f};
    glm::vec3 warm{0.3f, 0.3f, 0.0f};
    float alpha = 0.25f;
    float beta = 0.5f;
};

// Silhouettes darken towards `colour` where the surface turns away from the viewer:
//   e = clamp(sharpness·(1 − |n·V|/threshold), 0, 1),  m = clamp(2·|∇f|/gradient − 1, 0, 1),
//   C ← mix(C, colour, e·m): only where |∇f| exceeds half of `gradient` (data units per world
// unit; ≤ 0 picks 10% of the transfer function's range per smallest voxel spacing).
struct Silhouettes {
    bool enabled = false;
    glm::vec3 colour{0.0f};
    float threshold = 0.4f;
    float sharpness = 2.0f;
    float gradient = 0.0f;
};

// Depth cueing: d = clamp((t − near)/(far − near), 0, 1) over the view depth t;
//   C ← C·mix(1, mix(nearColour, farColour, d), strength),  α ← α·(1 − strength·d).
// near ≥ far picks the depth range of the volume's box for each frame.
struct DepthCue {
    bool enabled = false;
    glm::vec3 nearColour{1.0f, 0.95f, 0.85f};
    glm::vec3 farColour{0.45f, 0.55f, 0.85f};
    float strength = 0.7f;
    float near = 0.0f;
    float far = 0.0f;
};

constexpr int kMaxIsosurfaces = 4;

// A surface where the field crosses `value`, drawn with `rgba` (straight colour, opacity) where
// the ray crosses it, lit.
struct Isosurface {
    float value = 0.0f;
    glm::vec4 rgba{1.0f};
};

// Strokes (docs/flow.md#strokes): short streamlines of a vector volume drawn as pencil-like
// strokes, blended into each ray at their depth. Seeds: about `count` of them, each voxel's share
// ∝ |seedField| (a DerivedField, as int); each stroke runs `length` (world units) along the flow,
// half of it each way from its seed. Width (pixels) and opacity grow from tail to head, the tail
// fading; colour a grey pencil, the speed (a ramp over the strokes' speeds), the direction (|t|
// as RGB) or `colour`; the pencil texture breaks each stroke into grain.
enum class StrokeColour : int { Pencil = 0, Speed = 1, Direction = 2, Fixed = 3 };
struct Strokes {
    int count = 0;  // 0: no strokes
    int seedField = 0;
    float length = 0.0f;  // 0: 16 voxels of the field's grid
    float width = 2.0f;
    float opacity = 0.85f;
    StrokeColour colourMode = StrokeColour::Pencil;
    glm::vec3 colour{0.15f, 0.15f, 0.17f};
    bool pencil = true;
};

// Per-volume style (issue 8 gives each volume its own).
struct VolumeStyle {
    Projection projection = Projection::Composite;
    Shading shading = Shading::None;
    Lighting lighting;
    GoochTone gooch;
    Silhouettes silhouettes;
    DepthCue depthCue;
    // α ← α·g(|∇f|), g the gradient-opacity table that travels with the frame, covering
    // |∇f| ∈ [0, gradientOpacityMax] (clamped beyond).
    bool gradientOpacity = false;
    float gradientOpacityMax = 1.0f;
    int isoCount = 0;
    Isosurface iso[kMaxIsosurfaces];
    // The volume's optical density: a step's opacity α' = 1 − (1 − α)^(density·Δs/u), as if the
    // opacity unit distance u were u/density for this volume alone.
    float density = 1.0f;
    Strokes strokes;

    bool needsGradient() const {
        return projection == Projection::Composite &&
               (shading != Shading::None || silhouettes.enabled || gradientOpacity || isoCount > 0);
    }
};

constexpr int kMaxClipPlanes = 6;

// A clip plane keeps the half-space the normal points into: (p − point)·normal ≥ 0.
struct ClipPlane {
    glm::dvec3 point{0.0};
    glm::dvec3 normal{0.0, 0.0, 1.0};
};

// Applied identically in every brick. With capping, the surface where a ray enters the kept
// region through a plane or a face of the box, inside the volume, shows the data there:
// colour TF(v), opacity min(1, α_TF(v)·capGain) (capGain = 1/the table's largest opacity, so the
// most opaque class is solid), lit with the cut surface's normal when the style shades.
struct Clipping {
    int planeCount = 0;
    ClipPlane planes[kMaxClipPlanes];
    bool box = false;
    Box3d boxWorld;
    bool capping = true;
    float capGain = 1.0f;

    bool active() const { return planeCount > 0 || box; }
};

static_assert(std::is_trivially_copyable_v<VolumeStyle>);
static_assert(std::is_trivially_copyable_v<Clipping>);

}  // namespace kdswap
