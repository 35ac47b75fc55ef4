// A render rank's whole role: read and resample its brick, then each frame take the host's
// parameters, render the brick into its compositing frame and composite it with the other
// render ranks in visibility order, and hand its piece to the host. The collectives and their
// order are the session layer's (session/frame_protocol.h); the host makes them from its side
// (host/frame_loop.cpp).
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
#include "compositor/strategies.h"
#include "node/volume_renderer.h"
#include "session/brick_setup.h"
#include "session/frame_buffers.h"
#include "session/rank_bricks.h"
#include "src/frame_message.h"
#include "src/frame_times.h"
#include "src/io/volume_io.h"
#include "src/kd_tree.h"
#include "src/resample.h"
#include "src/volume_series.h"

namespace kdswap::node {

using session::BrickSetup;
using session::FrameBuffers;
using session::PeerFailed;
using session::PhaseHooks;
using session::VolumeSpec;

class RenderRank : public session::RankBricks {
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
    // What the bricks hold (session::RankBricks).
    float minValue(int i) const override { return layers_[static_cast<std::size_t>(i)].minValue; }
    float maxValue(int i) const override { return layers_[static_cast<std::size_t>(i)].maxValue; }
    long long nonFinite(int i) const override {
        return layers_[static_cast<std::size_t>(i)].nonFinite;
    }
    const std::vector<std::uint8_t>& labelsPresent(int i) const override {
        return layers_[static_cast<std::size_t>(i)].labels;
    }
    std::vector<double> histogram(int i, double lo, double hi, int bins) const override;

    // Renders the brick for `message` into the buffers' frame and composites it (binary swap
    // with the k-d tree's deepest siblings folded first, active rectangles only, the frame's
    // blend operator: over, or max/min/sum for the projections); see session::RankBricks.
    // `hooks`, at the render and composite phases' boundaries: the loop's fault points and
    // watchdog reports.
    comp::CompositeResult renderAndComposite(const FrameMessage& message, FrameBuffers& buffers,
                                             int deliverTo, RankFrameTimes& times,
                                             std::string& failure,
                                             const PhaseHooks& hooks) override;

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
        // The strokes drawn now were traced for this style's seeds and length, at this step.
        Strokes traced;
        int tracedStep = -1;
    };
    // Traces the strokes again where a volume's seeds, length or time step changed: collective
    // over comm_, decided by the frame's parameters alone, so every render rank takes part.
    void updateStrokes(const RenderParams& params);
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

// The bricks of a render rank on `renderComm` (session::BrickFactory).
session::BrickFactory renderRankFactory(const comp::Communicator& renderComm);

// The loop of every rank but the host: until the host's message says Quit (returns 0), Abort,
// or a frame fails (returns 1); on Load, the bricks of a new scene (session::loadBricks).
// `render` is this rank's bricks, on `renderComm`.
int runRenderLoop(const comp::Communicator& world, int host, const comp::Communicator& renderComm,
                  std::unique_ptr<session::RankBricks>& render, FrameBuffers& buffers);

}  // namespace kdswap::node
