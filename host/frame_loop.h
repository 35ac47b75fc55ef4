// The host's frame loop. Each frame reads top to bottom: take input (the source's next frame:
// the orbit's next camera, or the control stream's commands; host/frame_source.h),
// update the frame's parameters (styles resolved against the volume and the transfer
// function), broadcast them, render (when the host is also the only render rank), composite,
// deliver (the pieces into the host's frame, projections classified, the image written), and
// record timings. The render ranks run the same collectives from node/render_rank.h.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "compositor/communicator.h"
#include "host/setup.h"
#include "node/render_rank.h"
#include "node/volume_summary.h"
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
using VolumeData = node::VolumeSummary;

// What the frames are made from on the host: the options and headers (which a control stream
// changes between frames), the scene resolved from them, and what the render ranks found in the
// volumes (to resolve the scene again).
struct Session {
    HostState host;
    Scene scene;
    std::vector<VolumeData> data;
    node::BrickSetup brick;  // what the render ranks loaded
    // The host's wall time for the last load of the bricks: every render rank opened, read,
    // resampled and uploaded its bricks and all agreed (--stats "load_s").
    double loadSeconds = 0.0;
};

class FrameSource;

// Resolves the scene from the options, the volumes and their data: the default grey ramp
// when no transfer function was given, the label and weight tables, the camera, the
// gradient-opacity table. Warns of labels present but missing from a table. Throws
// kdswap::Error.
Scene resolveScene(HostState& host, const std::vector<VolumeData>& data);

// The frame parameters of frame `frame` of the orbit.
RenderParams frameParams(const HostState& host, const Scene& scene, int frame);
// Those parameters with the tables they need: the message the host broadcasts.
FrameMessage frameMessage(const HostState& host, const Scene& scene, int frame);

// Runs the frames until the last one, a failure on any rank, or a failed write; returns the
// exit code (the same every rank's loop returns). `status` ≠ 0 aborts before the first frame
// (the host's setup after the bricks failed). `local` is the host's own bricks, on
// `localComm`, when it is the only render rank (else empty and nullptr). A source's Load
// request loads a new scene's bricks (node::loadBricks); when that fails, the session's own
// are loaded again. A failure after the last frame (writing --stats) goes to `lastFailure`, for
// the final agreement of all ranks.
int runHostLoop(const comp::Communicator& world, Session& session, FrameSource& source,
                std::unique_ptr<node::RenderRank>& local, const comp::Communicator* localComm,
                node::FrameBuffers& buffers, int status, std::string* lastFailure);

}  // namespace kdswap::host
