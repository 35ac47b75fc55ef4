// The host's frame loop. Each frame reads top to bottom: take input (the source's next frame:
// the orbit's next camera, or the control stream's commands; host/frame_source.h),
// update the frame's parameters (styles resolved against the volume and the transfer
// function), broadcast them, render (when the host is also the only render rank), composite,
// deliver (the pieces into the host's frame, projections classified, the image written), and
// record timings. The collectives and their order are session/frame_protocol.h's; the render
// ranks make them from node/render_rank.h.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "compositor/communicator.h"
#include "host/scene.h"
#include "session/frame_protocol.h"

namespace kdswap::host {

class FrameSource;

// Runs the frames until the last one, a failure on any rank, or a failed write; returns the
// exit code (the same every rank's loop returns). `status` ≠ 0 aborts before the first frame
// (the host's setup after the bricks failed). `local` is the host's own bricks, made by
// `localFactory`, when it is the only render rank (else empty and nullptr). A source's Load
// request loads a new scene's bricks (session::loadBricks); when that fails, the session's own
// are loaded again. A failure after the last frame (writing --stats) goes to `lastFailure`, for
// the final agreement of all ranks.
int runHostLoop(const comp::Communicator& world, Session& session, FrameSource& source,
                std::unique_ptr<session::RankBricks>& local,
                const session::BrickFactory* localFactory, session::FrameBuffers& buffers,
                int status, std::string* lastFailure);

}  // namespace kdswap::host
