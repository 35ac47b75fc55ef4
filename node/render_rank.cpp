// The render rank: brick loading, the per-frame render and composite, and the render ranks'
// loop over the session's collectives (see render_rank.h).
#include "node/render_rank.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "compositor/agreement.h"
#include "compositor/frame_convert.h"
#include "compositor/gather.h"
#include "node/brick_read.h"
#include "node/occlusion.h"
#include "session/frame_protocol.h"
#include "session/stroke_lines.h"
#include "src/clock.h"
#include "src/fault_injection.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/scene_grid.h"

namespace kdswap::node {
namespace {

// Tiles of the occlusion pass: one corner ray per 8² pixels (1/64 of the rays).
constexpr int kOcclusionTile = 8;

// `render --dump-images DIR`: this render rank's first-frame brick image as DIR/rank_<r>.exr
// (float RGBA, premultiplied) and DIR/rank_<r>.json ({"active": [x0, y0, x1, y1], "position":
// visibility position}), the input of `kdswap bench composite --from DIR`.
void dumpBrickImage(const std::string& dir, const comp::Communicator& renderComm,
                    const comp::Frame& frame, const std::vector<int>& order) {
    const int r = renderComm.rank();
    const int position = static_cast<int>(std::find(order.begin(), order.end(), r) - order.begin());
    comp::Frame copy = frame;
    comp::clearOutsideActive(copy);
    writeImage(fmt(dir, "/rank_", r, ".exr"), comp::toImage(copy));
    const Rect& a = frame.active;
    const nlohmann::json meta = {{"active", {a.x0, a.y0, a.x1, a.y1}}, {"position", position}};
    const std::string path = fmt(dir, "/rank_", r, ".json");
    const std::string tmp = path + ".tmp";
    std::ofstream(tmp) << meta.dump() << "\n";
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw Error(fmt("--dump-images ", dir, ": cannot write ", path));
}

// The smallest box holding both (an empty one holds nothing).
Box3i bounding(const Box3i& a, const Box3i& b) {
    if (a.empty()) return b;
    if (b.empty()) return a;
    return {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)};
}

// |∂f/∂t| by central differences over the neighbouring steps `a` and `b` (`inv`: one over
// their distance in steps), data units per step; NaN where a step has no data.
ResampledBrick rateOf(const ResampledBrick& now, const ResampledBrick& a, const ResampledBrick& b,
                      float inv) {
    ResampledBrick rate = now;
    for (std::size_t k = 0; k < rate.values.size(); ++k)
        rate.values[k] = std::fabs(b.values[k] - a.values[k]) * inv;
    return rate;
}

}  // namespace

RenderRank::RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup)
    : RenderRank(renderComm, setup, renderComm.size(), renderComm.rank()) {}

RenderRank::RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup, int leafCount,
                       int leaf)
    : comm_(renderComm), setup_(setup) {
    KDSWAP_CHECK(!setup.volumes.empty());
    std::vector<VolumeInfo> placed(setup.volumes.size());
    for (std::size_t i = 0; i < setup.volumes.size(); ++i) {
        Layer layer;
        layer.series = openPlaced(setup.volumes[i], placed[i]);
        layer.placed = placed[i];
        layer.label = setup.volumes[i].label;
        layer.temporal = setup.volumes[i].temporal;
        layers_.push_back(std::move(layer));
    }
    grid_ = sceneGrid(placed);
    tree_ = std::make_unique<KdTree>(grid_.dims, leafCount);
    folds_ = tree_->deepestSiblingPairs();
    const Box3i leafBox = tree_->leafBox(leaf);
    const int ghost = ghostWidth(leafBox, setup.brickRes);
    brick_ = tree_->brick(leaf, ghost);
    layout_ = textureLayout(brick_, grid_.dims, setup.brickRes);
    if (setup.previewBricks) {
        // Half the full bricks' texels per axis (of their longest axis for native bricks); the
        // coarser texels' filters may reach further, so the ghosts are the wider of the two.
        const glm::ivec3 d = layout_.dims;
        const int full = setup.brickRes.native ? std::max({d.x, d.y, d.z}) : setup.brickRes.res;
        previewRes_ = BrickResolution{false, std::max(2, full / 2)};
        const int previewGhost = ghostWidth(leafBox, previewRes_);
        if (previewGhost > ghost) brick_ = tree_->brick(leaf, previewGhost);
        previewLayout_ = textureLayout(brick_, grid_.dims, previewRes_);
    }
    // What the brick will hold, before any of it is allocated, per volume: the region read
    // as floats (twice when a grid of its own low-passes it), a compressed file's decoder
    // and one decoded slice, and per texel the resampled float (three steps with temporal
    // enhancement, and their rates), the GL volume texture's copy and the gradient texture (4 + 4 +
    // 8 bytes).
    const auto texelsOf = [](const TextureLayout& l) {
        return static_cast<long long>(l.dims.x) * l.dims.y * l.dims.z;
    };
    const long long texels =
        texelsOf(layout_) + (setup.previewBricks ? texelsOf(previewLayout_) : 0);
    long long bytes = 0;
    for (Layer& layer : layers_) {
        // A scalar volume on the scene grid reads the brick's ghosted voxels; any other (a
        // grid of its own: rotated, flipped, placed by a transform; or a label map) the voxels
        // its texels map into.
        layer.onSceneGrid = !layer.label && onGrid(layer.placed, grid_);
        layer.read = layer.onSceneGrid ? brick_.ghosted
                                       : sourceRegion(layer.placed, layout_, grid_, layer.label);
        if (!layer.onSceneGrid && setup.previewBricks)
            layer.read = bounding(layer.read,
                                  sourceRegion(layer.placed, previewLayout_, grid_, layer.label));
        bytes += layer.read.voxelCount() * (layer.onSceneGrid || layer.label ? 4 : 8) +
                 readBufferBytes(*layer.series) + texels * (layer.temporal ? 28 : 16);
    }
    const long long limit =
        setup.maxMemory > 0 ? setup.maxMemory : defaultMemoryLimit(ranksOnThisNode());
    // The reads below are collective (a compressed file is decoded once per node): the render
    // ranks agree first that every one of them gets there.
    std::string failure = faultPoint(logRank(), kLoadFault, 0);
    try {
        if (failure.empty()) checkMemory(bytes, limit, placed[0].path, "a render rank's brick");
    } catch (const Error& e) {
        failure = e.what();
    }
    if (comm_.allMin(failure.empty() ? 1 : 0) == 0) {
        if (!failure.empty()) throw Error(failure);
        throw PeerFailed();
    }
    // Every step the first frame shows (with temporal enhancement, its neighbours too), read
    // and resampled by all render ranks alike before any GL work, which fails on one rank alone.
    for (std::size_t i = 0; i < layers_.size(); ++i) {
        Layer& layer = layers_[i];
        const int step = setup.volumes[i].step;
        if (step < 0 || step >= layer.series->steps()) continue;  // show() says so, below
        resampled(layer, step, true);
        if (layer.temporal) {
            resampled(layer, std::max(step - 1, 0), true);
            resampled(layer, std::min(step + 1, layer.series->steps() - 1), true);
        }
    }
    renderer_ = std::make_unique<VolumeRenderer>();
    if (setup.previewBricks) preview_ = std::make_unique<VolumeRenderer>();
    for (std::size_t i = 0; i < layers_.size(); ++i) {
        Layer& layer = layers_[i];
        const int step = setup.volumes[i].step;
        const Texels& stepTexels = resampled(layer, step);
        const ResampledBrick& r = stepTexels.full;
        layer.minValue = r.minValue;
        layer.maxValue = r.maxValue;
        if (layer.label) {
            layer.labels.assign(kMaxLabels / 8, 0);
            for (float v : r.values) {
                if (!std::isfinite(v)) continue;
                const int label = std::clamp(static_cast<int>(std::lround(v)), 0, kMaxLabels - 1);
                layer.labels[static_cast<std::size_t>(label / 8)] |=
                    static_cast<std::uint8_t>(1u << (label % 8));
            }
        }
        if (i == 0)
            renderer_->setBrick(r, grid_, layer.label);
        else
            renderer_->addLayer(r, layer.label);
        if (preview_ && i == 0) preview_->setBrick(stepTexels.preview, grid_, layer.label);
        if (preview_ && i > 0) preview_->addLayer(stepTexels.preview, layer.label);
        show(static_cast<int>(i), step);
    }
}

std::vector<double> RenderRank::histogram(int i, double lo, double hi, int bins) const {
    std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
    const Layer& layer = layers_[static_cast<std::size_t>(i)];
    const auto it = layer.steps.find(layer.step);
    if (it == layer.steps.end() || !(hi > lo)) return counts;
    const ResampledBrick& r = it->second.full;
    // Texel j of an axis sits at index lo + j·(hi − lo)/(dims − 1); owned: [owned.lo, owned.hi).
    const auto ownedRange = [&](int axis, int* first, int* last) {
        const double a = r.indexDomain.lo[axis], b = r.indexDomain.hi[axis];
        const int n = r.dims[axis];
        const double step = n > 1 ? (b - a) / (n - 1) : 1.0;
        *first = n, *last = -1;
        for (int j = 0; j < n; ++j) {
            const double x = a + j * step;
            if (x >= r.ownedIndexRegion.lo[axis] && x < r.ownedIndexRegion.hi[axis])
                *first = std::min(*first, j), *last = std::max(*last, j);
        }
    };
    int x0, x1, y0, y1, z0, z1;
    ownedRange(0, &x0, &x1);
    ownedRange(1, &y0, &y1);
    ownedRange(2, &z0, &z1);
    const double scale = bins / (hi - lo);
    for (int z = z0; z <= z1; ++z)
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const float v =
                    r.values[(static_cast<std::size_t>(z) * r.dims.y + y) * r.dims.x + x];
                if (!std::isfinite(v)) continue;
                const int bin = std::clamp(static_cast<int>((v - lo) * scale), 0, bins - 1);
                counts[static_cast<std::size_t>(bin)] += 1.0;
            }
    return counts;
}

const RenderRank::Texels& RenderRank::resampled(Layer& layer, int step, bool joint) {
    const auto it = layer.steps.find(step);
    if (it != layer.steps.end()) return it->second;
    // `joint` (the constructor's reads): every render rank reads at once (compressed files
    // decoded once a node); a step changed by a frame is read by each rank alone.
    const VolumeRegion region =
        joint ? readRegion(comm_, *layer.series, layer.read, step)
              : (layer.read.empty() ? VolumeRegion{} : layer.series->read(layer.read, step));
    if (layer.onSceneGrid && layer.steps.empty())
        for (int z = brick_.owned.lo.z; z < brick_.owned.hi.z; ++z)
            for (int y = brick_.owned.lo.y; y < brick_.owned.hi.y; ++y)
                for (int x = brick_.owned.lo.x; x < brick_.owned.hi.x; ++x)
                    if (!std::isfinite(region.at({x, y, z}))) ++layer.nonFinite;
    const auto onTexels = [&](const BrickResolution& res, const TextureLayout& layout) {
        return layer.onSceneGrid ? resampleBrick(region, brick_, grid_.dims, res)
                                 : resampleOnto(region, layer.placed, layout, grid_, layer.label);
    };
    Texels texels;
    texels.full = onTexels(setup_.brickRes, layout_);
    if (setup_.previewBricks) texels.preview = onTexels(previewRes_, previewLayout_);
    return layer.steps.emplace(step, std::move(texels)).first->second;
}

void RenderRank::show(int i, int step) {
    Layer& layer = layers_[static_cast<std::size_t>(i)];
    const int steps = layer.series->steps();
    if (step < 0 || step >= steps)
        throw Error(fmt("volume ", i + 1, ": time step ", step, ", expected 0 to ", steps - 1));
    if (step == layer.step) return;
    const Texels& now = resampled(layer, step);
    if (layer.step >= 0) {
        renderer_->updateBrick(i, now.full);
        if (preview_) preview_->updateBrick(i, now.preview);
    }
    if (layer.temporal) {
        // The rate over the neighbouring steps (one-sided at the ends).
        const int before = std::max(step - 1, 0), after = std::min(step + 1, steps - 1);
        const Texels& a = resampled(layer, before);
        const Texels& b = resampled(layer, after);
        const float inv = after > before ? 1.0f / static_cast<float>(after - before) : 0.0f;
        renderer_->setRate(i, rateOf(now.full, a.full, b.full, inv));
        if (preview_) preview_->setRate(i, rateOf(now.preview, a.preview, b.preview, inv));
    }
    layer.step = step;
    // Keep the steps the next frame may need (this one's neighbours), drop the rest.
    for (auto it = layer.steps.begin(); it != layer.steps.end();)
        it = std::abs(it->first - step) > (layer.temporal ? 1 : 0) ? layer.steps.erase(it)
                                                                   : std::next(it);
}

int RenderRank::showSteps(const RenderParams& params) {
    int reread = 0;
    for (int i = 0; i < static_cast<int>(layers_.size()); ++i) {
        if (params.timeStep[i] == layers_[static_cast<std::size_t>(i)].step) continue;
        show(i, params.timeStep[i]);
        ++reread;
    }
    return reread;
}

void RenderRank::updateStrokes(const RenderParams& params) {
    for (int i = 0; i < static_cast<int>(layers_.size()); ++i) {
        Layer& layer = layers_[static_cast<std::size_t>(i)];
        const Strokes& want = params.layers[i].style.strokes;
        if (want.count <= 0) continue;
        const int step = params.timeStep[i];
        if (layer.tracedStep == step && layer.traced.count == want.count &&
            layer.traced.seedField == want.seedField && layer.traced.length == want.length)
            continue;
        const std::vector<Stroke> strokes =
            session::traceStrokes(comm_, setup_.volumes[static_cast<std::size_t>(i)], step, want);
        renderer_->setStrokes(i, strokes);
        if (preview_) preview_->setStrokes(i, strokes);
        layer.traced = want;
        layer.tracedStep = step;
    }
}

comp::BlendOp blendOpOf(Projection projection) {
    switch (projection) {
        case Projection::Mip:
            return comp::BlendOp::Max;
        case Projection::Minip:
            return comp::BlendOp::Min;
        case Projection::Average:
            return comp::BlendOp::Sum;
        case Projection::Composite:
            break;
    }
    return comp::BlendOp::Over;
}

comp::CompositeResult RenderRank::renderAndComposite(const FrameMessage& message,
                                                     FrameBuffers& buffers, int deliverTo,
                                                     RankFrameTimes& rankTimes,
                                                     std::string& failure,
                                                     const PhaseHooks& hooks) {
    const RenderParams& params = message.params;
    PhaseTimes& times = rankTimes.phases;
    comp::Frame& frame = buffers.frame();
    const CameraFrame camera = cameraFrame(params.camera, double(params.width) / params.height);
    const std::vector<int> order = tree_->visibilityOrder(camera, grid_.origin, grid_.spacing);
    const std::vector<LayerTables> tables = layerTablesOf(message);
    auto t = Clock::now();
    if (hooks.before && failure.empty()) failure = hooks.before(kRender);
    if (hooks.begun) hooks.begun(kRender);  // a failure too: every report is sent each frame
    try {
        if (failure.empty()) showSteps(params);
    } catch (const Error& e) {
        failure = e.what();
    }
    // Every render rank, failed or not: the tracing is collective.
    try {
        updateStrokes(params);
    } catch (const Error& e) {
        if (failure.empty()) failure = e.what();
    }
    // The occlusion pass: every rank's tile opacities to every rank (all take part; a failed
    // pass sends zeros), then each ray stops at the opacity its front bricks leave.
    std::vector<float> front;
    const TileGrid grid = tileGrid(params.width, params.height, kOcclusionTile);
    if (params.occlusionPass && comm_.size() > 1 && params.method == RenderMethod::Raycast &&
        params.layers[0].style.projection == Projection::Composite && !params.fused) {
        std::vector<std::uint8_t> mine(static_cast<std::size_t>(grid.tilesX) * grid.tilesY, 0);
        try {
            mine =
                tileOpacity(grid, rendererFor(params).cornerOpacity(params, tables, grid.tileSize));
        } catch (const Error& e) {
            failure = e.what();
        }
        std::vector<std::uint8_t> all(mine.size() * comm_.size());
        comm_.allGather(mine.data(), mine.size(), all.data());
        std::vector<std::vector<std::uint8_t>> byRank(comm_.size());
        for (int r = 0; r < comm_.size(); ++r)
            byRank[r].assign(all.begin() + r * mine.size(), all.begin() + (r + 1) * mine.size());
        const int position =
            static_cast<int>(std::find(order.begin(), order.end(), comm_.rank()) - order.begin());
        front = frontTransmittance(grid, byRank, order, position);
    }
    try {
        if (failure.empty())
            rendererFor(params).render(params, tables, frame, nullptr, false,
                                       front.empty() ? nullptr : &front, grid.tileSize);
    } catch (const Error& e) {
        failure = e.what();
    }
    if (!failure.empty()) frame.active = {};
    times[kRender] = secondsSince(t);
    if (hooks.after) hooks.after(kRender);

    t = Clock::now();
    if (hooks.before && failure.empty()) failure = hooks.before(kComposite);
    if (!failure.empty()) frame.active = {};  // the rank still composites: an empty frame
    if (hooks.begun) hooks.begun(kComposite);
    if (frames_++ == 0 && !setup_.dumpDir.empty() && failure.empty()) {
        try {
            dumpBrickImage(setup_.dumpDir, comm_, frame, order);
        } catch (const Error& e) {
            failure = e.what();
        }
    }
    comp::CompositeOptions co;
    co.op = blendOpOf(params.layers[0].style.projection);
    co.shared = buffers.shared();
    co.deliverTo = buffers.shared() ? deliverTo : -1;
    co.halfMessages = buffers.halfMessages();
    comp::CompositeStats stats;
    const comp::CompositeResult piece = comp::composite(comm_, frame, order, folds_, co, &stats);
    times[kComposite] = secondsSince(t);
    rankTimes.roundsInPlace = stats.roundsInPlace;
    rankTimes.roundsByMessage = stats.rounds - stats.roundsInPlace;
    if (hooks.after) hooks.after(kComposite);
    return piece;
}

RenderCounters RenderRank::renderOnly(const FrameMessage& message, comp::Frame& frame,
                                      bool countSamples) {
    const RenderParams& params = message.params;
    RenderCounters counters;
    showSteps(params);
    updateStrokes(params);
    rendererFor(params).render(params, layerTablesOf(message), frame, &counters, countSamples);
    return counters;
}

session::BrickFactory renderRankFactory(const comp::Communicator& renderComm) {
    return [&renderComm](const BrickSetup& setup) -> std::unique_ptr<session::RankBricks> {
        return std::make_unique<RenderRank>(renderComm, setup);
    };
}

int runRenderLoop(const comp::Communicator& world, int host, const comp::Communicator& renderComm,
                  std::unique_ptr<session::RankBricks>& render, FrameBuffers& buffers) {
    using namespace session;  // the collectives of session/frame_protocol.h
    const BrickFactory factory = renderRankFactory(renderComm);
    FrameTables tables;
    for (int frame = 0;; ++frame) {
        const double cpuStart = processCpuSeconds();
        RankFrameTimes times;
        times.phases.fill(std::numeric_limits<double>::quiet_NaN());
        // A failure before the frame's message is still this frame's: the rank takes part in
        // every collective and the agreement ends the run.
        std::string failure;
        const auto fault = [&](int phase) { return faultPoint(world.rank(), phase, frame); };
        failure = fault(kBroadcast);
        comp::Requests reports;  // the watchdog's (FrameWatch), waited for as the loop goes on
        reportProgress(world, host, 0, reports);
        const auto t = Clock::now();
        const FrameMessage message = exchangeFrame(world, host, FrameMessage{}, tables);
        times.phases[kBroadcast] = secondsSince(t);
        if (message.params.command == FrameCommand::Load) {
            BrickSetup setup;
            std::vector<VolumeSummary> summary;
            loadBricks(world, host, &factory, render, setup, nullptr, &summary);
            --frame;  // not a frame
            continue;
        }
        if (message.params.command != FrameCommand::Render || !render)
            return message.params.command == FrameCommand::Quit ? 0 : 1;
        buffers.prepare(world, message.params);
        PhaseHooks hooks;
        hooks.before = fault;
        // Reports 1 and 2: rendering begun and done; 3 and 4: compositing begun and done.
        hooks.begun = [&](int phase) {
            reportProgress(world, host, phase == kRender ? 1 : 3, reports);
        };
        hooks.after = [&](int phase) {
            reportProgress(world, host, phase == kRender ? 2 : 4, reports);
        };
        const comp::CompositeResult piece =
            render->renderAndComposite(message, buffers, host, times, failure, hooks);
        if (failure.empty()) failure = fault(kGather);
        reportProgress(world, host, 5, reports);
        times.cpuSeconds = processCpuSeconds() - cpuStart;
        if (!finishFrame(world, host, piece, buffers, failure, times, nullptr)) return 1;
    }
}

}  // namespace kdswap::node
