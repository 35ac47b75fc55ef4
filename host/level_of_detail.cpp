// The level of detail of interactive sessions (see level_of_detail.h).
#include "host/level_of_detail.h"

#include <algorithm>

namespace kdswap::host {

std::optional<std::chrono::milliseconds> LevelOfDetail::untilRefine() const {
    if (!shownPreview_) return std::nullopt;
    return std::max(
        std::chrono::milliseconds(0),
        std::chrono::duration_cast<std::chrono::milliseconds>(lastInput_ + kRefine - Clock::now()));
}

void LevelOfDetail::toPreview(FrameMessage& message) const {
    // Fewer pixels and a longer step (opacity stays corrected for it), post-classified (a
    // pre-integrated segment costs 5–6 samples: PERFORMANCE.md), from the preview bricks.
    const Level& level = kLevels[level_];
    RenderParams& p = message.params;
    p.width = std::max(1, p.width / level.divisor);
    p.height = std::max(1, p.height / level.divisor);
    p.sampleDistance *= level.stepFactor;
    p.classification = Classification::Post;
    p.preview = true;
}

void LevelOfDetail::shown(bool preview, double seconds) {
    shownPreview_ = preview;
    if (!preview) return;
    lastInput_ = Clock::now();
    // A cheaper level when slower than the aim; a finer one when its last frame was within the
    // aim, or this one took under half of it (the view has changed: the volume covers fewer
    // pixels), so that the level does not flip each frame. The first preview compiles the
    // preview bricks' programs: its time says nothing.
    if (previews_++ == 0) return;
    levelSeconds_[level_] = seconds;
    const int last = static_cast<int>(std::size(kLevels)) - 1;
    const double finer = level_ > 0 ? levelSeconds_[level_ - 1] : 0.0;
    if (seconds > kAimSeconds && level_ < last)
        ++level_;
    else if (level_ > 0 && ((finer > 0 && finer <= kAimSeconds) || seconds < 0.5 * kAimSeconds))
        --level_;
}

}  // namespace kdswap::host
