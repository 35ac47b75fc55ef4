// The batch source: frames 0 … --frames − 1 of the orbit and the time series, each written to
// --out (frame numbers appended for a sequence) behind the next frame's render.
#pragma once

#include "host/frame_source.h"
#include "host/image_writer.h"

namespace kdswap::host {

class BatchSource : public FrameSource {
  public:
    std::optional<FrameMessage> next(Session& session) override;
    std::string deliver(const Session& session, const FrameMessage& message,
                        const comp::Frame& frame, const FrameStats& stats) override;
    std::string finish() override { return writer_.finish(); }
    bool interactive() const override { return false; }

  private:
    int frame_ = 0;
    ImageWriter writer_;
};

// How a frame is written: the background, the EXR pixel type and depth channel of the options.
WriteOptions writeOptions(const RenderOptions& options);

}  // namespace kdswap::host
