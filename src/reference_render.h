// The CPU reference renderer: the per-sample model of docs/styles.md in double precision and
// without OpenGL, written apart from the GPU shaders so that tests can hold every method, style
// and classification of node/volume_renderer to it, and the golden tests can integrate an
// analytic field at a fine step. For each pixel the ray is CameraFrame::pointAt(pixelNdc(px,
// py), t) and samples sit on the global planes t_k = k·Δs; a sample counts when its point lies
// in `worldBox` (closed), in the kept region of the clipping, and the field there is finite.
#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <vector>

#include "src/box.h"
#include "src/camera.h"
#include "src/gradient_opacity.h"
#include "src/image.h"
#include "src/render_params.h"
#include "src/render_style.h"
#include "src/transfer_function.h"

namespace kdswap {

struct ReferenceParams {
    Camera camera;
    int width = 128;
    int height = 128;
    double sampleDistance = 1.0;       // Δs: world units between slicing planes (view depth)
    double opacityUnitDistance = 1.0;  // u in α' = 1 − (1 − α)^(Δs·stepScale/u)
    bool withDepth = false;
    float depthThreshold = 0.5f;  // first sample with α ≥ threshold (and α > 0)
    Classification classification = Classification::Post;
    float earlyTermination = 1.0f;  // stop at this accumulated opacity (≥ 1: never)
    float gradientEpsilon = 0.0f;
    // Central differences of the field step this far along each world axis (the voxel
    // spacing of the grid the renderer samples).
    glm::dvec3 gradientStep{1.0};
    VolumeStyle style;
    Clipping clip;
};

// The renderer's parameters; `sampleDistance` > 0 overrides params.sampleDistance (a finer
// step for golden references: the opacity correction keeps the result step-independent up to
// the discretisation error).
ReferenceParams referenceParams(const RenderParams& params, glm::dvec3 gradientStep,
                                double sampleDistance = 0.0);

using ScalarField = std::function<double(const glm::dvec3& world)>;

// Premultiplied RGBA, the final image (projections classified), accumulated front to back
// with the style of params.style (docs/styles.md). Depth (when asked) is the view depth of the
// first sample, isosurface crossing or cap whose classified opacity reaches depthThreshold,
// kNoDepth where none. `gradientOpacity` is needed when params.style.gradientOpacity.
Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox,
                      const GradientOpacity* gradientOpacity = nullptr);

// The reference's per-point styles, for the fused reference (renderReferenceFused, below): the
// shaded and silhouetted colour of straight colour c with field gradient g (world units; no
// normal at or below epsilon), seen along −view; and depth cueing at view depth t.
glm::dvec3 referenceStyled(const VolumeStyle& style, const glm::dvec3& c, const glm::dvec3& g,
                           double epsilon, const glm::dvec3& view);
void referenceDepthCue(const DepthCue& cue, double t, glm::dvec3* colour, double* alpha);
// The opacity α' of a step of `style` whose classified opacity is α (docs/styles.md, "The
// samples"), `exponent` the step's length over the opacity unit distance (of an integrated
// segment: its share of one).
double referenceStepOpacity(const VolumeStyle& style, double alpha, double exponent);

// One volume of a fused reference render: its field in world space (NaN outside its box),
// classification (a scalar transfer function, or a label map's straight RGBA per label value,
// the field then giving the label at the nearest voxel), style and weight.
struct ReferenceLayer {
    ScalarField field;
    Box3d worldBox;
    bool label = false;
    TransferFunction tf;
    std::vector<glm::vec4> labels;
    VolumeStyle style;
    double gradientEpsilon = 0.0;
    bool visible = true;
    int weightBy = -1;                                 // weight fusion: the weighting volume
    std::function<double(double)> weight;              // its value → this volume's opacity factor
    const GradientOpacity* gradientOpacity = nullptr;  // when style.gradientOpacity
};

// The fused sample of docs/fusion.md, front to back over the union of the layers' boxes, in
// double precision and without OpenGL: per sample every layer classified (post), styled
// (gradient opacity, shading and silhouettes from the central differences of its field — a
// label map's of its region, label ≠ 0 — and depth cueing), opacity-corrected, then fused by
// `fusion`, after each visible layer's isosurfaces crossed since the sample before (lit by its
// shading, Phong when none, and its own gradient; nearest first, whatever the mode). A projection
// (layers[0].style.projection, the same for every layer) projects each visible layer's values along
// the ray over the samples some visible layer has (the average: sum over their count), then
// classifies and fuses those values once, unstyled, by their classified opacities (alternate as
// intermix). params.style and params.classification are ignored.
Image renderReferenceFused(const ReferenceParams& params, const std::vector<ReferenceLayer>& layers,
                           Fusion fusion);

}  // namespace kdswap
