// Where the host's frame loop (host/frame_loop.h) takes its next frame from and where each
// finished frame goes: a batch (the orbit of --frames, written to --out; host/batch_source.h)
// or a control stream of commands (host/control_source.h). The loop itself is the same for
// every source, and the render ranks cannot tell them apart.
#pragma once

#include <optional>
#include <string>

#include "compositor/frame.h"
#include "host/scene.h"
#include "host/stats.h"
#include "src/frame_message.h"
#include "src/log.h"

namespace kdswap::host {

class FrameSource {
  public:
    virtual ~FrameSource() = default;
    // The next frame's message, built from `session`, which the source may change first;
    // nothing when the session ends. Blocks until the source has input.
    virtual std::optional<FrameMessage> next(Session& session) = 0;
    // The frame of the last next(), composited and classified on the host, with its timings.
    // An error returned ends the session as a failure (the batch's failed write).
    virtual std::string deliver(const Session& session, const FrameMessage& message,
                                const comp::Frame& frame, const FrameStats& stats) = 0;
    // After the last frame: waits for what is in flight; an error fails the run.
    virtual std::string finish() { return {}; }
    // Whether a session of commands (control, viewer): SIGINT/SIGTERM then end it normally;
    // they interrupt a batch, which fails.
    virtual bool interactive() const { return true; }

    // A new scene for the session: what next() asks for with a FrameCommand::Load message. The
    // loop loads its bricks on the render ranks and calls loaded().
    struct Load {
        HostState host;
        session::BrickSetup brick;
    };
    virtual Load takeLoad() { throw Error("this source loads no scenes"); }
    // After a Load: `error` empty when `session` now holds the new scene, else why not (the
    // session is as it was).
    virtual void loaded(const Session& /*session*/, const std::string& /*error*/) {}
};

}  // namespace kdswap::host
