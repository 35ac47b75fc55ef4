// The host's frame loop. Each frame reads top to bottom: take input (the orbit's next camera),
// update the frame's parameters (styles resolved against the volume and the transfer
// function), broadcast them, render (when the host is also the only render rank), composite,
// deliver (the pieces into the host's frame, projections classified, the image written), and
// record timings. The render ranks run the same collectives from node/render_rank.h.
#pragma once

#include "compositor/communicator.h"
#include "host/setup.h"
#include "node/render_rank.h"
#include "src/camera.h"
#include "src/gradient_opacity.h"
#include "src/transfer_function.h"

namespace kdswap::host {

// What the frames are made of, resolved once on the host before the first frame.
struct Scene {
    TransferFunction tf;
    GradientOpacity gradientOpacity;  // filled when the style uses it
    Camera baseCamera;
};

// Resolves the scene from the options, the volume and the data range: the default grey ramp
// when no transfer function was given, the camera, the gradient-opacity table. Throws
// kdswap::Error.
Scene resolveScene(HostState& host, double dataMin, double dataMax);

// The frame parameters of frame `frame` of the orbit.
RenderParams frameParams(const HostState& host, const Scene& scene, int frame);

// Runs the frames until the last one, a failure on any rank, or a failed write; returns the
// exit code (the same every rank's loop returns). `status` ≠ 0 aborts before the first frame
// (the host's setup after the bricks failed). `local` is the host's own brick when it is the
// only render rank, else nullptr. A failure after the last frame (writing --stats) goes to
// `lastFailure`, for the final agreement of all ranks.
int runHostLoop(const comp::Communicator& world, HostState& host, const Scene& scene,
                node::RenderRank* local, node::FrameBuffers& buffers, int status,
                std::string* lastFailure);

}  // namespace kdswap::host
