// The compositing frames of a rank (see frame_buffers.h).
#include "session/frame_buffers.h"

#include "src/image.h"

namespace kdswap::session {

void FrameBuffers::prepare(const comp::Communicator& world, const RenderParams& params) {
    if (made_ && frame_.width == params.width && frame_.height == params.height &&
        frame_.depth.empty() != params.withDepth)
        return;
    shared_.reset();
    const std::size_t pixels = static_cast<std::size_t>(params.width) * params.height;
    frame_ = comp::Frame{};
    frame_.format = comp::PixelFormat::Rgba32f;
    frame_.width = params.width, frame_.height = params.height;
    frame_.color.assign(pixels * 16, 0);
    frame_.depth.assign(params.withDepth ? pixels : 0, kNoDepth);
    if (sharedFrames_) shared_ = std::make_unique<comp::SharedFrames>(world, frame_);
    made_ = true;
}

}  // namespace kdswap::session
