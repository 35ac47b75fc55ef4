// A render rank's whole role: read and resample its brick, then each frame take the host's
// parameters, render the brick into its compositing frame and composite it with the other
// render ranks in visibility order, and hand its piece to the host. The host runs the same
// per-frame collectives from its side (host/frame_loop.cpp), in the same order:
//   exchangeFrame (broadcast of the frame message) → FrameBuffers::prepare → [render ranks:
//   RenderRank::renderAndComposite] → finishFrame (gather onto the host, agreement, timings).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "compositor/communicator.h"
#include "compositor/shared_frames.h"
#include "compositor/strategies.h"
#include "node/brick_setup.h"
#include "node/volume_renderer.h"
#include "src/frame_message.h"
#include "src/frame_times.h"
#include "src/kd_tree.h"
#include "src/resample.h"
#include "src/volume_io.h"
#include "src/volume_series.h"

namespace kdswap::node {

// A volume of `spec`, opened and placed (its header, and the scene's transform).
std::unique_ptr<VolumeSeries> openPlaced(const VolumeSpec& spec, VolumeInfo& placed);

// Every rank's frame for the compositing engine (rgba32f, + depth), the host's included, in
// the node's shared window (`shared`) so that render ranks of one node composite in place and
// the last round writes into the host's frame; with `shared` off, every round and the gather
// go by message.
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

// What a frame's loop does at the render and composite phases' boundaries: `before(phase)` as
// one starts (fault points: a failure it returns is the phase's), then `begun(phase)`, and
// `after(phase)` once it ended (the watchdog's reports).
struct PhaseHooks {
    std::function<std::string(int)> before;
    std::function<void(int)> begun, after;
};

// What a render rank's constructor throws, instead of kdswap::Error, when another render rank
// failed before the reads that all of them make together: this rank has no failure of its own
// to report (makeRenderRank reports the others').
struct PeerFailed {};

class RenderRank {
  public:
    // Reads this rank's brick of every volume and its ghosts (render rank r of `renderComm`
    // owns leaf r of the k-d tree over the scene grid, src/scene_grid.h), resamples each onto
    // the brick's texels and uploads them. Collective over `renderComm` (node/brick_read.h).
    // Throws kdswap::Error, or PeerFailed.
    RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup);
    // Leaf `leaf` of a k-d tree of `leafCount` leaves instead (benchmarks render every brick
    // of a decomposition in one process; such a rank only renders, it never composites).
    RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup, int leafCount,
               int leaf);

    // The scene grid the bricks are cut from (src/scene_grid.h).
    const VolumeInfo& grid() const { return grid_; }
    int volumeCount() const { return static_cast<int>(layers_.size()); }
    // Of volume i's resampled brick's finite samples (the first volume's by default).
    float minValue(int i = 0) const { return layers_[static_cast<std::size_t>(i)].minValue; }
    float maxValue(int i = 0) const { return layers_[static_cast<std::size_t>(i)].maxValue; }
    // NaN/Inf among the owned voxels (of volumes on the scene grid).
    long long nonFinite(int i = 0) const { return layers_[static_cast<std::size_t>(i)].nonFinite; }
    // A label map's label values present in the brick: bit v of byte v/8, kMaxLabels bits
    // (empty for scalar volumes); values beyond the table range set the last bit.
    const std::vector<std::uint8_t>& labelsPresent(int i) const {
        return layers_[static_cast<std::size_t>(i)].labels;
    }
    // Counts of volume i's shown step's finite samples in `bins` bins over [lo, hi] (the ends
    // clamped), of the texels in the brick's owned region only, so that the ranks' counts add up
    // to the scene's.
    std::vector<double> histogram(int i, double lo, double hi, int bins) const;

    // Renders the brick for `message` into the buffers' frame and composites it (binary swap
    // with the k-d tree's deepest siblings folded first, active rectangles only, the frame's
    // blend operator: over, or max/min/sum for the projections). A failure while rendering is
    // caught into `failure` and the rank composites an empty frame, so that every render rank
    // still completes the composite; finishFrame then ends the run on every rank. `hooks`, at
    // the render and composite phases' boundaries: the loop's fault points and watchdog reports.
    // `times` gets the two phases' seconds and the composite's rounds by path.
    comp::CompositeResult renderAndComposite(const FrameMessage& message, FrameBuffers& buffers,
                                             int deliverTo, RankFrameTimes& times,
                                             std::string& failure, const PhaseHooks& hooks = {});

    // Renders the brick into `frame` alone, no composite (benchmarks); `countSamples` also
    // counts the volume samples. Throws kdswap::Error.
    RenderCounters renderOnly(const FrameMessage& message, comp::Frame& frame, bool countSamples);

    // Shows each volume's time step of `params` (RenderParams::timeStep): a volume whose step
    // changed is re-read (its brick region of that step), resampled and re-uploaded; the others
    // are left alone. Returns how many volumes were re-read. Throws kdswap::Error.
    int showSteps(const RenderParams& params);

  private:
    const comp::Communicator& comm_;
    BrickSetup setup_;
    VolumeInfo grid_;
    std::unique_ptr<KdTree> tree_;
    std::vector<std::pair<int, int>> folds_;
    std::unique_ptr<VolumeRenderer> renderer_;
    std::unique_ptr<VolumeRenderer> preview_;  // the preview bricks (BrickSetup::previewBricks)
    VolumeRenderer& rendererFor(const RenderParams& params) {
        return params.preview && preview_ ? *preview_ : *renderer_;
    }
    // A time step's texels: on the full bricks, and on the preview bricks when there are some.
    struct Texels {
        ResampledBrick full, preview;
    };
    struct Layer {
        std::unique_ptr<VolumeSeries> series;
        VolumeInfo placed;
        Box3i read;  // the voxels of each step the brick's texels need
        bool onSceneGrid = false, label = false, temporal = false;
        int step = -1;  // shown
        // Resampled steps kept: the shown one and, with temporal enhancement, its neighbours.
        std::map<int, Texels> steps;
        float minValue = 0.0f, maxValue = 0.0f;
        long long nonFinite = 0;
        std::vector<std::uint8_t> labels;
    };
    // `joint`: collective over comm_, every render rank reading at once (the constructor).
    const Texels& resampled(Layer& layer, int step, bool joint = false);
    void show(int i, int step);
    std::vector<Layer> layers_;
    Brick brick_;
    TextureLayout layout_;
    BrickResolution previewRes_;  // of the preview bricks, when there are some
    TextureLayout previewLayout_;
    int frames_ = 0;
};

// The compositor's operator for a projection.
comp::BlendOp blendOpOf(Projection projection);

// The host broadcasts `message` (ignored elsewhere); every rank of `world` returns it as
// decoded, or an Abort (the host logging why) when the bytes do not decode. A table unchanged
// since the last exchange travels as a few bytes (src/frame_message.h): `tables` holds what
// this rank sent and received, kept by its loop across frames.
class FrameWatch;

struct FrameTables {
    TableCache sent, received;
};
// On the host, `watch` bounds the broadcast's wait.
FrameMessage exchangeFrame(const comp::Communicator& world, int host, const FrameMessage& message,
                           FrameTables& tables, FrameWatch* watch = nullptr);

// A frame's closing collectives, on every rank of `world` alike: the pieces go into the host's
// frame (comp::gatherInPlace, timed into times' gather phase), all agree on success (the first
// failure's message printed once, by the host), then the timings reach the host (`all`:
// world.size() entries there, ignored elsewhere). Returns whether every rank succeeded.
bool finishFrame(const comp::Communicator& world, int host, const comp::CompositeResult& piece,
                 FrameBuffers& buffers, const std::string& failure, RankFrameTimes times,
                 std::vector<RankFrameTimes>* all);

struct VolumeSummary;

// The host's frame watchdog (--frame-timeout). Every render rank tells the host, each loop,
// that it waits for the frame's message, and then when it begins and ends rendering and
// compositing and when it begins the gather (reportProgress: kFrameReports ints in that order,
// non-blocking). The host's FrameWatch waits for them at most `seconds` from the frame's start.
// When some do not come, the ranks that sent the fewest are those that stopped (the others wait
// for them in a collective: the occlusion pass, the composite): the host names them and the
// phase, and ends every rank (MPI_Abort, exit 1).
constexpr int kFrameReports = 6;
void reportProgress(const comp::Communicator& world, int host, int report,
                    comp::Requests& requests);

class FrameWatch {
  public:
    // On the host, at the top of each loop (`seconds` ≤ 0: no limit; no render ranks: nothing):
    // takes every rank's first report (it waits for the message).
    FrameWatch(const comp::Communicator& world, int host, int frame, double seconds);
    // The message is a frame to render: takes the other reports too.
    void expectFrame();
    // Every render rank's first `count` reports, each by the deadline, or the run ends here.
    void await(int count);
    // Seconds left before the deadline (≤ 0 without one).
    double secondsLeft() const;
    // The broadcast of the frame's message did not complete in time: names the ranks that did
    // not come to it and ends every rank.
    [[noreturn]] void broadcastLate();

  private:
    [[noreturn]] void late(int report, const std::vector<int>& ranks);
    const comp::Communicator& world_;
    int host_ = 0, frame_ = 0;
    double seconds_ = 0.0;
    std::chrono::steady_clock::time_point deadline_;
    std::vector<int> ranks_;
    std::vector<int> got_;
    std::array<comp::Requests, kFrameReports> byReport_;
    int awaited_ = 0;
};

// Collective over `world`: the render ranks (`renderComm` given) drop `rank`'s bricks and load
// `setup`'s (unless `mine`, a failure this rank already had, is set); all agree on success: the
// host logs the first failure, or gets it in `failure` when given. False: no rank has bricks.
bool makeRenderRank(const comp::Communicator& world, int host, const comp::Communicator* renderComm,
                    std::unique_ptr<RenderRank>& rank, const BrickSetup& setup,
                    std::string mine = {}, std::string* failure = nullptr);

// FrameCommand::Load, on every rank of `world` alike after the frame message: the host's
// `setup` reaches every rank (set there, read elsewhere); the render ranks (`renderComm` given)
// drop their bricks and load the new ones into `rank`; all agree on success, the host getting
// the first failure in `failure`; then all bring the volumes' summary together
// (node/volume_summary.h) into `summary`. A failed load leaves the render ranks without bricks:
// the host then loads the session's own again, or ends the run.
bool loadBricks(const comp::Communicator& world, int host, const comp::Communicator* renderComm,
                std::unique_ptr<RenderRank>& rank, BrickSetup& setup, std::string* failure,
                std::vector<VolumeSummary>* summary);

// The loop of every rank but the host: until the host's message says Quit (returns 0), Abort,
// or a frame fails (returns 1); on Load, the bricks of a new scene (loadBricks). `render` is
// this rank's bricks, on `renderComm`.
int runRenderLoop(const comp::Communicator& world, int host, const comp::Communicator& renderComm,
                  std::unique_ptr<RenderRank>& render, FrameBuffers& buffers);

}  // namespace kdswap::node
