// Every rank's frame for the compositing engine (rgba32f, + depth), the host's included, in the
// node's shared window (`shared`) so that render ranks of one node composite in place and the
// last round writes into the host's frame; with `shared` off, every round and the gather go by
// message.
#pragma once

#include <memory>

#include "compositor/communicator.h"
#include "compositor/frame.h"
#include "compositor/shared_frames.h"
#include "src/render_params.h"

namespace kdswap::session {

class FrameBuffers {
  public:
    // `halfMessages`: pixel messages carry half-float colours (comp::CompositeOptions).
    explicit FrameBuffers(bool shared, bool halfMessages = false)
        : sharedFrames_(shared), halfMessages_(halfMessages) {}
    // Makes the frames for `params`' size and depth layout. Collective over `world` when they
    // change: every rank calls it with the same params.
    void prepare(const comp::Communicator& world, const RenderParams& params);
    // Collective: gives the window back.
    void release() { shared_.reset(); }

    comp::Frame& frame() { return frame_; }
    const comp::SharedFrames* shared() const { return shared_.get(); }
    bool sharedFrames() const { return sharedFrames_; }
    bool halfMessages() const { return halfMessages_; }

  private:
    bool sharedFrames_ = true;
    bool halfMessages_ = false;
    bool made_ = false;
    comp::Frame frame_;
    std::unique_ptr<comp::SharedFrames> shared_;
};

}  // namespace kdswap::session
