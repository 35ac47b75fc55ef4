// The render rank: brick loading, the per-frame render and composite, and the frame protocol
// that the host shares (see render_rank.h).
#include "node/render_rank.h"

#include <mpi.h>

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
#include "node/occlusion.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/scene_grid.h"

namespace kdswap::node {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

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

void broadcastBytes(const comp::Communicator& comm, std::vector<char>& bytes, int root) {
    std::uint64_t size = bytes.size();
    comm.broadcast(&size, sizeof size, root);
    bytes.resize(size);
    if (size) comm.broadcast(bytes.data(), size, root);
}

}  // namespace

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

RenderRank::RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup)
    : RenderRank(renderComm, setup, renderComm.size(), renderComm.rank()) {}

std::unique_ptr<VolumeSource> openPlaced(const VolumeSpec& spec, VolumeInfo& placed) {
    auto source = openVolume(spec.path, spec.hasRaw ? &spec.raw : nullptr);
    placed = source->info();
    if (spec.hasTransform) applyTransform(placed, spec.transform, placed.path + ": transform");
    return source;
}

RenderRank::RenderRank(const comp::Communicator& renderComm, const BrickSetup& setup, int leafCount,
                       int leaf)
    : comm_(renderComm), setup_(setup) {
    KDSWAP_CHECK(!setup.volumes.empty());
    std::vector<VolumeInfo> placed(setup.volumes.size());
    std::vector<std::unique_ptr<VolumeSource>> sources;
    for (std::size_t i = 0; i < setup.volumes.size(); ++i)
        sources.push_back(openPlaced(setup.volumes[i], placed[i]));
    grid_ = sceneGrid(placed);
    tree_ = std::make_unique<KdTree>(grid_.dims, leafCount);
    folds_ = tree_->deepestSiblingPairs();
    const int ghost = ghostWidth(tree_->leafBox(leaf), setup.brickRes);
    const Brick brick = tree_->brick(leaf, ghost);
    const TextureLayout layout = textureLayout(brick, grid_.dims, setup.brickRes);
    // What the brick will hold, before any of it is allocated, per volume: the region read
    // as floats (twice when a grid of its own low-passes it), a compressed file's decoded
    // bytes, and per texel the resampled float, the GL volume texture's copy and the gradient
    // texture (4 + 4 + 8 bytes).
    const long long texels = static_cast<long long>(layout.dims.x) * layout.dims.y * layout.dims.z;
    std::vector<Box3i> reads;
    std::vector<bool> onSceneGrid;
    long long bytes = 0;
    for (std::size_t i = 0; i < placed.size(); ++i) {
        const VolumeSpec& spec = setup.volumes[i];
        // A scalar volume on the scene grid reads the brick's ghosted voxels; any other (a
        // grid of its own: rotated, flipped, placed by a transform; or a label map) the voxels
        // its texels map into.
        const bool own = !spec.label && onGrid(placed[i], grid_);
        onSceneGrid.push_back(own);
        reads.push_back(own ? brick.ghosted : sourceRegion(placed[i], layout, grid_, spec.label));
        bytes += reads.back().voxelCount() * (own || spec.label ? 4 : 8) +
                 sources[i]->wholeDecodeBytes() + texels * 16;
    }
    const long long limit =
        setup.maxMemory > 0 ? setup.maxMemory : defaultMemoryLimit(ranksOnThisNode());
    checkMemory(bytes, limit, placed[0].path, "a render rank's brick");
    renderer_ = std::make_unique<VolumeRenderer>();
    for (std::size_t i = 0; i < placed.size(); ++i) {
        const VolumeSpec& spec = setup.volumes[i];
        const Box3i& read = reads[i];
        const bool own = onSceneGrid[i];
        const VolumeRegion region = read.empty() ? VolumeRegion{} : sources[i]->read(read);
        Layer layer;
        if (own)
            for (int z = brick.owned.lo.z; z < brick.owned.hi.z; ++z)
                for (int y = brick.owned.lo.y; y < brick.owned.hi.y; ++y)
                    for (int x = brick.owned.lo.x; x < brick.owned.hi.x; ++x)
                        if (!std::isfinite(region.at({x, y, z}))) ++layer.nonFinite;
        const ResampledBrick resampled =
            own ? resampleBrick(region, brick, grid_.dims, setup.brickRes)
                : resampleOnto(region, placed[i], layout, grid_, spec.label);
        layer.minValue = resampled.minValue;
        layer.maxValue = resampled.maxValue;
        if (spec.label) {
            layer.labels.assign(kMaxLabels / 8, 0);
            for (float v : resampled.values) {
                if (!std::isfinite(v)) continue;
                const int label = std::clamp(static_cast<int>(std::lround(v)), 0, kMaxLabels - 1);
                layer.labels[static_cast<std::size_t>(label / 8)] |=
                    static_cast<std::uint8_t>(1u << (label % 8));
            }
        }
        layers_.push_back(std::move(layer));
        if (i == 0)
            renderer_->setBrick(resampled, grid_, spec.label);
        else
            renderer_->addLayer(resampled, spec.label);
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
                                                     PhaseTimes& times, std::string& failure) {
    const RenderParams& params = message.params;
    comp::Frame& frame = buffers.frame();
    const CameraFrame camera = cameraFrame(params.camera, double(params.width) / params.height);
    const std::vector<int> order = tree_->visibilityOrder(camera, grid_.origin, grid_.spacing);
    const GradientOpacity* go = params.style.gradientOpacity ? &message.gradientOpacity : nullptr;
    auto t = Clock::now();
    const TransferFunction tf = message.transferFunction();
    // The occlusion pass: every rank's tile opacities to every rank (all take part; a failed
    // pass sends zeros), then each ray stops at the opacity its front bricks leave.
    std::vector<float> front;
    const TileGrid grid = tileGrid(params.width, params.height, kOcclusionTile);
    if (params.occlusionPass && comm_.size() > 1 && params.method == RenderMethod::Raycast &&
        params.style.projection == Projection::Composite && !params.fused) {
        std::vector<std::uint8_t> mine(static_cast<std::size_t>(grid.tilesX) * grid.tilesY, 0);
        try {
            mine = tileOpacity(grid, renderer_->cornerOpacity(params, tf, go, grid.tileSize));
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
            renderer_->render(params, tf, go, frame, nullptr, false,
                              front.empty() ? nullptr : &front, grid.tileSize, &message);
    } catch (const Error& e) {
        failure = e.what();
    }
    if (!failure.empty()) frame.active = {};
    times[kRender] = secondsSince(t);

    t = Clock::now();
    if (frames_++ == 0 && !setup_.dumpDir.empty() && failure.empty()) {
        try {
            dumpBrickImage(setup_.dumpDir, comm_, frame, order);
        } catch (const Error& e) {
            failure = e.what();
        }
    }
    comp::CompositeOptions co;
    co.op = blendOpOf(params.style.projection);
    co.shared = buffers.shared();
    co.deliverTo = buffers.shared() ? deliverTo : -1;
    const comp::CompositeResult piece = comp::composite(comm_, frame, order, folds_, co);
    times[kComposite] = secondsSince(t);
    return piece;
}

RenderCounters RenderRank::renderOnly(const FrameMessage& message, comp::Frame& frame,
                                      bool countSamples) {
    const RenderParams& params = message.params;
    RenderCounters counters;
    renderer_->render(params, message.transferFunction(),
                      params.style.gradientOpacity ? &message.gradientOpacity : nullptr, frame,
                      &counters, countSamples, nullptr, 0, &message);
    return counters;
}

FrameMessage exchangeFrame(const comp::Communicator& world, int host, const FrameMessage& message) {
    std::vector<char> bytes;
    if (world.rank() == host) bytes = encodeFrame(message);
    broadcastBytes(world, bytes, host);
    return decodeFrame(bytes);
}

bool finishFrame(const comp::Communicator& world, int host, const comp::CompositeResult& piece,
                 FrameBuffers& buffers, const std::string& failure, RankFrameTimes times,
                 std::vector<RankFrameTimes>* all) {
    const auto t = Clock::now();
    comp::gatherInPlace(world, host, piece, buffers.frame(), buffers.shared());
    times.phases[kGather] = secondsSince(t);
    const bool ok = comp::agreeOnSuccess(world, host, failure);
    if (world.rank() == host) all->resize(world.size());
    world.gather(&times, sizeof times, world.rank() == host ? all->data() : nullptr, host);
    return ok;
}

int runRenderLoop(const comp::Communicator& world, int host, RenderRank& render,
                  FrameBuffers& buffers) {
    for (;;) {
        const double cpuStart = processCpuSeconds();
        RankFrameTimes times;
        times.phases.fill(std::numeric_limits<double>::quiet_NaN());
        const auto t = Clock::now();
        const FrameMessage message = exchangeFrame(world, host, FrameMessage{});
        times.phases[kBroadcast] = secondsSince(t);
        if (message.params.command != FrameCommand::Render)
            return message.params.command == FrameCommand::Quit ? 0 : 1;
        buffers.prepare(world, message.params);
        std::string failure;
        const comp::CompositeResult piece =
            render.renderAndComposite(message, buffers, host, times.phases, failure);
        times.cpuSeconds = processCpuSeconds() - cpuStart;
        if (!finishFrame(world, host, piece, buffers, failure, times, nullptr)) return 1;
    }
}

}  // namespace kdswap::node
