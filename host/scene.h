// What the frames are made of on the host: the scene resolved from the options, the volumes'
// headers and what the render ranks found in them (the transfer functions, label, weight and
// temporal tables, the camera, the gradient-opacity table), the session that holds them, and
// each frame's parameters and message. No collective here: the frame loop
// (host/frame_loop.h) broadcasts what these make.
#pragma once

#include <vector>

#include "host/setup.h"
#include "session/brick_setup.h"
#include "session/volume_summary.h"
#include "src/camera.h"
#include "src/frame_message.h"
#include "src/gradient_opacity.h"
#include "src/transfer_function.h"

namespace kdswap::host {

// One volume's tables in a fused scene.
struct LayerScene {
    TransferFunction tf;            // scalar volumes
    std::vector<glm::vec4> labels;  // label maps: straight RGBA per label value
    std::vector<float> weight;      // weight fusion: kWeightTableSize entries, else empty
    double weightMin = 0.0, weightMax = 1.0;
    std::vector<glm::vec2> temporal;  // temporal enhancement: (colour weight, opacity) by rate
    double rateMax = 1.0;             // the temporal table's rate domain [0, rateMax]
    GradientOpacity gradientOpacity;  // when the volume's style uses it
};

// What the frames are made of, resolved once on the host before the first frame.
struct Scene {
    TransferFunction tf;              // the first volume's
    GradientOpacity gradientOpacity;  // filled when the style uses it
    Camera baseCamera;
    std::vector<LayerScene> layers;  // every volume's, when host.fused()
};

// What the render ranks found in each volume's bricks.
using VolumeData = session::VolumeSummary;

// What the frames are made from on the host: the options and headers (which a control stream
// changes between frames), the scene resolved from them, and what the render ranks found in the
// volumes (to resolve the scene again).
struct Session {
    HostState host;
    Scene scene;
    std::vector<VolumeData> data;
    session::BrickSetup brick;  // what the render ranks loaded
    // The host's wall time for the last load of the bricks: every render rank opened, read,
    // resampled and uploaded its bricks and all agreed (--stats "load_s").
    double loadSeconds = 0.0;
};

// Resolves the scene from the options, the volumes and their data: the default grey ramp
// when no transfer function was given, the label and weight tables, the camera, the
// gradient-opacity table. Warns of labels present but missing from a table. Throws
// kdswap::Error.
Scene resolveScene(HostState& host, const std::vector<VolumeData>& data);

// The frame parameters of frame `frame` of the orbit.
RenderParams frameParams(const HostState& host, const Scene& scene, int frame);
// Those parameters with the tables they need: the message the host broadcasts.
FrameMessage frameMessage(const HostState& host, const Scene& scene, int frame);

}  // namespace kdswap::host
