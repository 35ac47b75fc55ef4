// The batch source (see batch_source.h).
#include "host/batch_source.h"

#include "host/stop_signals.h"

namespace kdswap::host {

WriteOptions writeOptions(const RenderOptions& o) {
    WriteOptions w;
    w.background = o.background;
    w.exrPixel = o.exrPixel;
    w.exrDepth = o.depth;
    return w;
}

std::optional<FrameMessage> BatchSource::next(Session& session) {
    if (frame_ >= session.host.options.frames || stopRequested()) return std::nullopt;
    return frameMessage(session.host, session.scene, frame_++);
}

std::string BatchSource::deliver(const Session& session, const FrameMessage& message,
                                 const comp::Frame& frame, const FrameStats&) {
    const RenderOptions& o = session.host.options;
    // Written behind the next frame; a failed write shows here one frame later, and the next
    // frame's message tells every rank to stop.
    return writer_.submit(framePath(o.out, message.params.frame, o.frames), frame, writeOptions(o));
}

}  // namespace kdswap::host
