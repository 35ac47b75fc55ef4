// The window source (`kdswap render --window`): the session driven from a desktop window on
// the host's display (SDL2, drawn by its software renderer: no GL outside node/). The mouse and
// keys are the viewer page's (docs/viewer.md#the-desktop-window): drag to orbit, right- or
// shift-drag to pan, the wheel to zoom; r resets the view, o toggles orthographic, s saves the
// full frame, q or Esc quits. Each move becomes a control command applied to the session
// (host/control_source.h), so the window can do nothing a script cannot. Events are taken
// between frames, every waiting one first (the latest parameters win); while the view moves the
// frames are previews (host/level_of_detail.h), scaled to the window, and once it rests the
// full frame follows. Resizing the window resizes the image.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "host/frame_source.h"

namespace kdswap::host {

class WindowSource : public FrameSource {
  public:
    // Opens a window of the image's size. Throws kdswap::Error (one line) without a display.
    explicit WindowSource(const RenderOptions& options);
    ~WindowSource() override;
    WindowSource(const WindowSource&) = delete;
    WindowSource& operator=(const WindowSource&) = delete;

    std::optional<FrameMessage> next(Session& session) override;
    std::string deliver(const Session& session, const FrameMessage& message,
                        const comp::Frame& frame, const FrameStats& stats) override;
    std::string finish() override;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace kdswap::host
