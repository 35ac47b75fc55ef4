// The level of detail of an interactive session (the viewer, host/viewer_source.h; the window,
// host/window_source.h): while the user moves the view, frames are previews — drawn from the
// preview bricks, post-classified, with fewer pixels and a longer step — and once input has
// stopped (a drag let go, or kRefine without input) the full frame follows. Each preview's
// level comes from the last ones' frame times, aiming at kAimSeconds a frame.
#pragma once

#include <chrono>
#include <iterator>
#include <optional>

#include "src/clock.h"
#include "src/frame_message.h"

namespace kdswap::host {

class LevelOfDetail {
  public:
    // Without input for this long, the view is at rest.
    static constexpr std::chrono::milliseconds kRefine{250};
    // The preview's frame time to aim at: a page or window that waits for a frame before it
    // sends the next move makes an input wait for the frame in flight and then for its own,
    // about two frames.
    static constexpr double kAimSeconds = 0.05;
    // The previews, cheapest last: the image size divided by `divisor` each way, the step
    // times `stepFactor`.
    struct Level {
        int divisor;
        double stepFactor;
    };
    static constexpr Level kLevels[] = {{2, 2.0}, {3, 2.0}, {4, 2.0}, {4, 3.0},
                                        {4, 4.0}, {5, 4.0}, {6, 4.0}};

    // An input that moves the view: previews until it rests.
    void input() { lastInput_ = Clock::now(); }
    // The input has ended (a drag let go): the next frame is the full one.
    void rest() { lastInput_ = Clock::now() - kRefine; }
    bool resting() const { return Clock::now() - lastInput_ >= kRefine; }
    // Whether the frame shown is a preview and the view has come to rest: the full frame is due.
    bool refineDue() const { return shownPreview_ && resting(); }
    // How long until the full frame is due (nothing when the frame shown is a full one).
    std::optional<std::chrono::milliseconds> untilRefine() const;

    // Makes `message` the next preview, at the current level.
    void toPreview(FrameMessage& message) const;
    // A frame was shown (`preview` or full) that took `seconds` on the host: picks the next
    // preview's level, and rest counts from now (the page sends its next move when a frame
    // arrives, not when the one before was asked for).
    void shown(bool preview, double seconds);

  private:
    Clock::time_point lastInput_ = Clock::now() - kRefine;  // at rest
    bool shownPreview_ = false;
    int level_ = 0;                                 // of kLevels, the next preview's
    double levelSeconds_[std::size(kLevels)] = {};  // each level's last frame time (0: none)
    int previews_ = 0;
};

}  // namespace kdswap::host
