// The parameters of one frame, broadcast by the host at the top of every frame. RenderParams
// is trivially copyable and goes as bytes; variable-size payloads (the transfer-function
// table, the gradient-opacity table) follow as tagged, length-prefixed byte streams (see
// wire.h and src/frame_message.h).
#pragma once

#include <glm/glm.hpp>
#include <type_traits>

#include "src/camera.h"
#include "src/render_style.h"

namespace kdswap {

// Load: the render ranks drop their bricks and load those of the brick setup that follows the
// message (session::loadBricks), for a session that loads a new scene.
enum class FrameCommand : int { Render = 0, Quit = 1, Abort = 2, Load = 3 };

// One volume of the frame: its classification range and style. A frame of one volume has one
// layer (RenderParams::volumeCount 1), whose table is FrameMessage::transferTable; the fused
// sample's layers (RenderParams::fused) have theirs in FrameMessage::layerTables.
struct VolumeLayer {
    double tfRangeMin = 0.0;  // scalar volumes: the table covers [min, max]
    double tfRangeMax = 1.0;
    bool visible = true;
    // A label map: sampled nearest, never interpolated; its table has one entry per label
    // value 0 … n − 1 (straight RGBA), values outside it transparent.
    bool label = false;
    // Weight fusion: α ← α·w(value of volume weightBy), w the weight table over
    // [weightMin, weightMax] (FrameMessage::weightTables[i]); −1: not weighted.
    int weightBy = -1;
    double weightMin = 0.0;
    double weightMax = 1.0;
    // |∇f| (data units per world unit) at or below which a sample has no normal: lit as if it
    // faced the light, never a silhouette. The host sets it from the transfer function.
    float gradientEpsilon = 0.0f;
    // Temporal enhancement: at rate r = |∂f/∂t| (data units per step), the colour mixes
    // towards temporalColour by g(r) and the opacity scales by o(r), (g, o) the temporal table
    // (FrameMessage::temporalTables[i]) over r ∈ [0, rateMax].
    bool temporal = false;
    double rateMax = 1.0;
    glm::vec3 temporalColour{1.0f, 0.15f, 0.1f};
    VolumeStyle style;
};

struct RenderParams {
    FrameCommand command = FrameCommand::Render;
    int frame = 0;
    int width = 512;
    int height = 512;
    Camera camera;
    double sampleDistance = 1.0;       // world units between slicing planes
    double opacityUnitDistance = 1.0;  // α' = 1 − (1 − α)^(Δs/u)
    bool withDepth = false;
    float depthThreshold = 0.5f;  // sample opacity that counts as the first opaque hit
    RenderMethod method = RenderMethod::Raycast;
    Classification classification = Classification::Pre;
    // A ray stops once its accumulated opacity reaches this (≥ 1: never; ray casting only).
    float earlyTermination = 0.99f;
    // Skip empty bricks, rectangles and macro cells (off: take every sample, for measurements).
    bool emptySpaceSkipping = true;
    // Ray casting: before rendering, the render ranks exchange coarse tile opacities, and each
    // ray stops at the opacity its front bricks leave (node/occlusion.h). Composite only.
    bool occlusionPass = true;
    Clipping clip;
    // The fused sample (several volumes, or a label map): each of the volumeCount volumes
    // classified and styled by its layer, fused per sample. Off: one volume, layers[0], whose
    // projection is every layer's (fused volumes are projected together).
    bool fused = false;
    // Render from the preview bricks (half the texels per axis) where the render ranks keep
    // them (interactive sessions, node::BrickSetup::previewBricks); the full ones elsewhere.
    // (Beside `fused`, in its padding: RenderParams travels as its bytes.)
    bool preview = false;
    int volumeCount = 1;
    // The time step each volume shows this frame (0 for volumes that are not series): a render
    // rank re-reads a volume's brick only when its step changes.
    int timeStep[kMaxVolumes] = {0, 0, 0, 0};
    Fusion fusion = Fusion::Intermix;
    VolumeLayer layers[kMaxVolumes];
};
static_assert(std::is_trivially_copyable_v<RenderParams>);

}  // namespace kdswap
