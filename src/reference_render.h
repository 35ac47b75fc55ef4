// The CPU reference renderer: the same rays and slicing planes as node/volume_renderer, in
// double precision and without OpenGL, so tests can check the GL renderer against it and the
// golden tests can integrate an analytic field at a fine step. For each pixel the ray is
// CameraFrame::pointAt(pixelNdc(px, py), t) and samples sit on the global planes t_k = k·Δs;
// a sample counts when its point lies in `worldBox` (closed) and the field there is finite.
#pragma once

#include <functional>
#include <glm/glm.hpp>

#include "src/box.h"
#include "src/camera.h"
#include "src/image.h"
#include "src/render_params.h"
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
};

// The renderer's parameters; `sampleDistance` > 0 overrides params.sampleDistance (a finer
// step for golden references: the opacity correction keeps the result step-independent up to
// the discretisation error).
ReferenceParams referenceParams(const RenderParams& params, double sampleDistance = 0.0);

using ScalarField = std::function<double(const glm::dvec3& world)>;

// Premultiplied RGBA, accumulated front to back C += (1 − A)·(rgb·α', α'), with the opacity
// of each sample corrected for the ray length per plane, α' = 1 − (1 − α)^(Δs·stepScale/u).
// Depth (when asked) is the view depth t_k of the first sample with α ≥ depthThreshold,
// kNoDepth where none. Non-finite field values are skipped (transparent). Perspective rays
// only sample t > 0.
Image renderReference(const ReferenceParams& params, const TransferFunction& tf,
                      const ScalarField& field, const Box3d& worldBox);

}  // namespace kdswap
