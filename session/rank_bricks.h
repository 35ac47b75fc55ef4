// A rank's bricks as the session's collectives see them (session/frame_protocol.h): what they
// hold, for the volumes' summary, and the frame they render and composite. node::RenderRank is
// the one implementation; the session layer knows no GL.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "compositor/strategies.h"
#include "session/brick_setup.h"
#include "session/frame_buffers.h"
#include "src/frame_message.h"
#include "src/frame_times.h"

namespace kdswap::session {

// What a frame's loop does at the render and composite phases' boundaries: `before(phase)` as
// one starts (fault points: a failure it returns is the phase's), then `begun(phase)`, and
// `after(phase)` once it ended (the watchdog's reports).
struct PhaseHooks {
    std::function<std::string(int)> before;
    std::function<void(int)> begun, after;
};

// What a rank's bricks' construction throws, instead of kdswap::Error, when another render rank
// failed before the reads that all of them make together: this rank has no failure of its own
// to report (makeBricks reports the others').
struct PeerFailed {};

class RankBricks {
  public:
    virtual ~RankBricks() = default;

    // Of volume i's resampled brick's finite samples.
    virtual float minValue(int i) const = 0;
    virtual float maxValue(int i) const = 0;
    // NaN/Inf among the owned voxels (of volumes on the scene grid).
    virtual long long nonFinite(int i) const = 0;
    // A label map's label values present in the brick: bit v of byte v/8, kMaxLabels bits
    // (empty for scalar volumes); values beyond the table range set the last bit.
    virtual const std::vector<std::uint8_t>& labelsPresent(int i) const = 0;
    // Counts of volume i's shown step's finite samples in `bins` bins over [lo, hi] (the ends
    // clamped), of the texels in the brick's owned region only, so that the ranks' counts add
    // up to the scene's.
    virtual std::vector<double> histogram(int i, double lo, double hi, int bins) const = 0;

    // Renders the brick for `message` into the buffers' frame and composites it with the other
    // render ranks' in visibility order. A failure while rendering is caught into `failure` and
    // the rank composites an empty frame, so that every render rank still completes the
    // composite; finishFrame then ends the run on every rank. `times` gets the two phases'
    // seconds and the composite's rounds by path.
    virtual comp::CompositeResult renderAndComposite(const FrameMessage& message,
                                                     FrameBuffers& buffers, int deliverTo,
                                                     RankFrameTimes& times, std::string& failure,
                                                     const PhaseHooks& hooks) = 0;
};

// Makes a render rank's bricks of `setup` (collective over the render ranks). Throws
// kdswap::Error, or PeerFailed.
using BrickFactory = std::function<std::unique_ptr<RankBricks>(const BrickSetup& setup)>;

}  // namespace kdswap::session
