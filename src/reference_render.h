// The CPU reference renderer, one for one volume and for several: the per-sample model of
// docs/styles.md and docs/fusion.md in double precision and without OpenGL, written apart from
// the GPU shaders so that tests can hold every method, style, classification and fusion mode
// of node/volume_renderer to it, and the golden tests can integrate an analytic field at a fine
// step. For each pixel the ray is CameraFrame::pointAt(pixelNdc(px, py), t) and samples sit on
// the global planes t_k = k·Δs; a sample counts when its point lies in the union of the
// volumes' boxes (closed) and in the kept region of the clipping; a volume takes part where
// its field is finite inside its own box.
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
    // Central differences of the field step this far along each world axis (the voxel
    // spacing of the grid the renderer samples).
    glm::dvec3 gradientStep{1.0};
    Clipping clip;
    // The volume of the one-volume renderReference (below): its style and gradient epsilon.
    VolumeStyle style;
    float gradientEpsilon = 0.0f;
};

// The renderer's parameters; `sampleDistance` > 0 overrides params.sampleDistance (a finer
// step for golden references: the opacity correction keeps the result step-independent up to
// the discretisation error).
ReferenceParams referenceParams(const RenderParams& params, glm::dvec3 gradientStep,
                                double sampleDistance = 0.0);

using ScalarField = std::function<double(const glm::dvec3& world)>;

// One volume of a reference render: its field in world space (NaN outside its box),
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

// Premultiplied RGBA, the final image (projections classified), accumulated front to back.
// Per sample every visible layer is classified (post; pre-integrated where params say so, of
// one scalar volume only), styled (shading and silhouettes from the central differences of its
// field — a label map's of its region, label ≠ 0 — then its step's opacity times its gradient
// opacity, then depth cueing) and fused by `fusion`, after each visible layer's isosurfaces
// crossed since the sample before (lit by its shading, Phong when none, and its own gradient;
// nearest first, whatever the mode). A clip cap is drawn for one scalar volume. A projection
// (layers[0].style.projection, the same for every layer) projects each visible layer's values
// along the ray over the samples some visible layer has (the average: sum over their count),
// then classifies and fuses those values once, unstyled, by their classified opacities
// (alternate as intermix). Depth (when asked) is the view depth of the first sample,
// isosurface crossing or cap whose classified opacity reaches depthThreshold, kNoDepth where
// none. params.style and params.gradientEpsilon are not read.
Image renderReference(const ReferenceParams& params, const std::vector<ReferenceLayer>& layers,
                      Fusion fusion);

// One volume: the layer of `field` in `worldBox` with params.style and params.gradientEpsilon.
// `gradientOpacity` is needed when params.style.gradientOpacity.
Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox,
                      const GradientOpacity* gradientOpacity = nullptr);

}  // namespace kdswap
