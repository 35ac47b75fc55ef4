// The host program and the frame loop. Rank 0 parses the command line and scene, validates
// them and broadcasts a setup message; render ranks read their bricks and agree on success;
// then each frame reads top to bottom: take input, update parameters, broadcast, render,
// composite, deliver, record timings.
#include "host/app.h"

#include <mpi.h>
#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "compositor/communicator.h"
#include "compositor/frame_convert.h"
#include "compositor/gather.h"
#include "compositor/shared_frames.h"
#include "compositor/strategies.h"
#include "host/bench_composite.h"
#include "host/options.h"
#include "host/stats.h"
#include "node/volume_renderer.h"
#include "src/kd_tree.h"
#include "src/log.h"
#include "src/render_params.h"
#include "src/resample.h"
#include "src/transfer_function.h"
#include "src/volume_io.h"
#include "src/wire.h"

namespace kdswap::host {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr int kHost = 0;

// How the setup ended on the host: go on rendering, stop with success (help, info), or stop
// with failure.
enum SetupStatus : int { kSetupRender = 0, kSetupExit = 1, kSetupFailed = 2 };

// What every render rank needs before the first frame.
struct Setup {
    int status = kSetupFailed;
    int exitCode = 1;
    std::string volume;
    bool hasRaw = false;
    RawLayout raw;
    BrickResolution brickRes;
    std::string dumpDir;  // render --dump-images
    bool sharedFrames = true;
};

enum SetupTag : std::uint32_t {
    kTagStatus = 1,
    kTagExit,
    kTagVolume,
    kTagHasRaw,
    kTagRaw,
    kTagRes,
    kTagDump,
    kTagShared
};

std::vector<char> encode(const Setup& s) {
    ByteWriter w;
    w.put(kTagStatus, s.status);
    w.put(kTagExit, s.exitCode);
    w.putVector(kTagVolume, std::vector<char>(s.volume.begin(), s.volume.end()));
    w.put(kTagHasRaw, static_cast<int>(s.hasRaw));
    w.put(kTagRaw, s.raw);
    w.put(kTagRes, s.brickRes);
    w.putVector(kTagDump, std::vector<char>(s.dumpDir.begin(), s.dumpDir.end()));
    w.put(kTagShared, static_cast<int>(s.sharedFrames));
    return w.bytes();
}

Setup decode(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    Setup s;
    s.status = r.get<int>(kTagStatus);
    s.exitCode = r.get<int>(kTagExit);
    const auto v = r.getVector<char>(kTagVolume);
    s.volume.assign(v.begin(), v.end());
    s.hasRaw = r.get<int>(kTagHasRaw) != 0;
    s.raw = r.get<RawLayout>(kTagRaw);
    s.brickRes = r.get<BrickResolution>(kTagRes);
    const auto d = r.getVector<char>(kTagDump);
    s.dumpDir.assign(d.begin(), d.end());
    s.sharedFrames = r.get<int>(kTagShared) != 0;
    return s;
}

// `render --dump-images DIR`: this render rank's first-frame brick image as DIR/rank_<r>.exr
// (float RGBA, premultiplied) and DIR/rank_<r>.json ({"active": [x0, y0, x1, y1], "position":
// visibility position}), the input of `kdswap bench composite --from DIR`.
void dumpBrickImage(const std::string& dir, const comp::Communicator& renderComm,
                    const node::BrickImage& brick, const std::vector<int>& order) {
    const int r = renderComm.rank();
    const int position = static_cast<int>(std::find(order.begin(), order.end(), r) - order.begin());
    writeImage(fmt(dir, "/rank_", r, ".exr"), brick.image);
    const nlohmann::json meta = {
        {"active", {brick.rect.x0, brick.rect.y0, brick.rect.x1, brick.rect.y1}},
        {"position", position}};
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

// Agrees on success across all ranks. On failure, the lowest failing rank's message reaches
// the host, which prints it once: one error line however many ranks failed.
bool agreeOnSuccess(const comp::Communicator& world, const std::string& failure) {
    const int failed = failure.empty() ? 0 : 1;
    if (world.allMin(1 - failed) == 1) return true;
    const int first = world.allMin(failed ? world.rank() : world.size());
    if (first == kHost) {
        if (world.rank() == kHost) logError(failure);
        return false;
    }
    if (world.rank() == first) {
        std::vector<char> bytes(failure.begin(), failure.end());
        std::uint64_t size = bytes.size();
        world.send(&size, sizeof size, kHost, 7);
        world.send(bytes.data(), bytes.size(), kHost, 8);
    } else if (world.rank() == kHost) {
        std::uint64_t size = 0;
        world.recv(&size, sizeof size, first, 7);
        std::vector<char> bytes(size);
        world.recv(bytes.data(), size, first, 8);
        setLogRank(first, true);
        logError(std::string(bytes.begin(), bytes.end()));
        setLogRank(kHost, true);
    }
    return false;
}

// Cores this process may run on (mpirun's binding shows here).
int usableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
    return std::max(1, CPU_COUNT(&set));
}

int runInfo(const InfoOptions& o) {
    auto source = openVolume(o.volume, o.raw ? &*o.raw : nullptr);
    const VolumeInfo& info = source->info();
    const VolumeRegion all = source->read(info.indexBox());
    const ValueRange range = valueRange(all);
    std::printf("path:    %s\nformat:  %s\ndims:    %d %d %d\ntype:    %s\n", info.path.c_str(),
                info.format.c_str(), info.dims.x, info.dims.y, info.dims.z,
                scalarTypeName(info.type));
    std::printf("spacing: %g %g %g\norigin:  %g %g %g\nrange:   %g %g\n", info.spacing.x,
                info.spacing.y, info.spacing.z, info.origin.x, info.origin.y, info.origin.z,
                range.min, range.max);
    if (range.nonFinite) std::printf("non-finite voxels: %lld\n", range.nonFinite);
    return 0;
}

// The host's view of the run: options plus what it derived from the volume header.
struct HostState {
    RenderOptions options;
    VolumeInfo volume;
    TransferFunctionSpec tfSpec;
    bool tfGiven = false;
};

// Host-side setup: parse, validate, check the volume header. Throws kdswap::Error.
Setup hostSetup(int argc, char** argv, HostState& state) {
    Setup setup;
    const Command command = parseCommandLine(argc, argv);
    if (command.kind == CommandKind::Exit) {
        std::printf("%s\n", command.exitMessage.c_str());
        setup.status = kSetupExit;
        setup.exitCode = command.exitCode;
        return setup;
    }
    if (command.kind == CommandKind::Info) {
        setup.status = kSetupExit;
        setup.exitCode = runInfo(command.info);
        return setup;
    }
    state.options = command.render;
    const RenderOptions& o = state.options;
    validateOptions(o);
    // The header tells the dims, spacing and whether the file holds what it claims; the
    // voxels are read by the render ranks.
    state.volume = openVolume(o.volume, o.raw ? &*o.raw : nullptr)->info();
    if (!o.transferFunction.empty()) {
        state.tfSpec = readTransferFunction(o.transferFunction);
        state.tfGiven = true;
    } else if (!o.transferFunctionJson.empty()) {
        state.tfSpec = parseTransferFunction(o.transferFunctionJson, o.transferFunctionWhat);
        state.tfGiven = true;
    }
    setup.status = kSetupRender;
    setup.exitCode = 0;
    setup.volume = o.volume;
    setup.hasRaw = o.raw.has_value();
    if (o.raw) setup.raw = *o.raw;
    setup.brickRes = o.brickRes;
    setup.dumpDir = o.dumpImages;
    setup.sharedFrames = o.sharedFrames;
    return setup;
}

// A render rank's brick, resampled and uploaded.
struct RenderRank {
    std::unique_ptr<KdTree> tree;
    std::vector<std::pair<int, int>> folds;
    std::unique_ptr<node::VolumeRenderer> renderer;
    VolumeInfo volume;
    float minValue = std::numeric_limits<float>::infinity();
    float maxValue = -std::numeric_limits<float>::infinity();
    long long nonFinite = 0;  // in the owned voxels
};

void loadBrick(const Setup& setup, const comp::Communicator& renderComm, RenderRank& rank) {
    auto source = openVolume(setup.volume, setup.hasRaw ? &setup.raw : nullptr);
    rank.volume = source->info();
    rank.tree = std::make_unique<KdTree>(rank.volume.dims, renderComm.size());
    rank.folds = rank.tree->deepestSiblingPairs();
    const int leaf = renderComm.rank();
    const int ghost = ghostWidth(rank.tree->leafBox(leaf), setup.brickRes);
    const Brick brick = rank.tree->brick(leaf, ghost);
    const VolumeRegion region = source->read(brick.ghosted);
    for (int z = brick.owned.lo.z; z < brick.owned.hi.z; ++z)
        for (int y = brick.owned.lo.y; y < brick.owned.hi.y; ++y)
            for (int x = brick.owned.lo.x; x < brick.owned.hi.x; ++x)
                if (!std::isfinite(region.at({x, y, z}))) ++rank.nonFinite;
    const ResampledBrick resampled = resampleBrick(region, brick, rank.volume.dims, setup.brickRes);
    rank.minValue = resampled.minValue;
    rank.maxValue = resampled.maxValue;
    rank.renderer = std::make_unique<node::VolumeRenderer>();
    rank.renderer->setBrick(resampled, rank.volume);
}

// Frame parameters from the options: the camera of frame i of the orbit.
RenderParams frameParams(const HostState& s, const Camera& base, const TransferFunction& tf,
                         int frame) {
    const RenderOptions& o = s.options;
    RenderParams p;
    p.command = FrameCommand::Render;
    p.frame = frame;
    p.width = o.width;
    p.height = o.height;
    p.camera = azimuth(base, o.orbitDegrees * frame / o.frames);
    const glm::dvec3 sp = s.volume.spacing;
    p.sampleDistance = o.sampleDistance.value_or(std::min({sp.x, sp.y, sp.z}));
    p.opacityUnitDistance = o.opacityUnitDistance.value_or((sp.x + sp.y + sp.z) / 3.0);
    p.tfRangeMin = tf.rangeMin();
    p.tfRangeMax = tf.rangeMax();
    p.withDepth = o.depth;
    p.depthThreshold = o.depthThreshold;
    return p;
}

std::string runMetadata(const HostState& s, int worldSize, int renderRanks) {
    const RenderOptions& o = s.options;
    nlohmann::json meta = {
        {"ranks", worldSize},
        {"render_ranks", renderRanks},
        {"volume", o.volume},
        {"dims", {s.volume.dims.x, s.volume.dims.y, s.volume.dims.z}},
        {"size", {o.width, o.height}},
        {"brick_res",
         o.brickRes.native ? nlohmann::json("native") : nlohmann::json(o.brickRes.res)},
        {"compositing", o.sharedFrames ? "shared window" : "messages"},
    };
    return meta.dump();
}

}  // namespace

int run(int argc, char** argv) {
    // Ranks waiting in MPI yield the core instead of spinning: on a workstation the host and
    // render ranks share cores with llvmpipe's threads, and oversubscribed benchmark ranks
    // share them with each other. (Open MPI reads this at MPI_Init; a user's setting wins.)
    setenv("OMPI_MCA_mpi_yield_when_idle", "1", 0);
    // `kdswap bench ...` is its own program (host/bench_composite.cpp): every rank composites.
    if (argc > 1 && std::string(argv[1]) == "bench") return runBench(argc, argv);
    MPI_Init(&argc, &argv);
    const comp::Communicator world(MPI_COMM_WORLD);
    setLogRank(world.rank(), world.rank() == kHost);
    const bool isHost = world.rank() == kHost;
    const bool isRenderRank = world.size() == 1 || world.rank() != kHost;

    // 1. The host parses and validates; everyone learns the outcome from one broadcast.
    HostState host;
    Setup setup;
    std::vector<char> setupBytes;
    if (isHost) {
        try {
            setup = hostSetup(argc, argv, host);
        } catch (const Error& e) {
            logError(e.what());
            setup = Setup{};
        }
        setupBytes = encode(setup);
    }
    broadcastBytes(world, setupBytes, kHost);
    setup = decode(setupBytes);
    if (setup.status != kSetupRender) {
        MPI_Finalize();
        return setup.status == kSetupExit ? setup.exitCode : 1;
    }

    // 2. Render ranks read and resample their bricks; all ranks agree on success.
    MPI_Comm renderHandle = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split(MPI_COMM_WORLD, isRenderRank ? 0 : MPI_UNDEFINED, world.rank(),
                              &renderHandle));
    std::optional<comp::Communicator> renderComm;
    RenderRank rank;
    std::string failure;
    if (isRenderRank) {
        renderComm.emplace(renderHandle);
        MPI_Comm local = MPI_COMM_NULL;
        KDSWAP_MPI(
            MPI_Comm_split_type(renderHandle, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local));
        int localRanks = 1;
        KDSWAP_MPI(MPI_Comm_size(local, &localRanks));
        KDSWAP_MPI(MPI_Comm_free(&local));
        node::setRenderThreads(std::max(1, usableCores() / localRanks));
        try {
            loadBrick(setup, *renderComm, rank);
        } catch (const Error& e) {
            failure = e.what();
        }
    }
    if (!agreeOnSuccess(world, failure)) {
        if (renderHandle != MPI_COMM_NULL) MPI_Comm_free(&renderHandle);
        MPI_Finalize();
        return 1;
    }

    // The data range (for the default transfer function) and the non-finite count.
    double range[2] = {isRenderRank ? -rank.minValue : -HUGE_VAL,
                       isRenderRank ? rank.maxValue : -HUGE_VAL};
    double globalRange[2] = {0.0, 0.0};
    KDSWAP_MPI(MPI_Allreduce(range, globalRange, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD));
    long long nonFinite = 0;
    KDSWAP_MPI(
        MPI_Reduce(&rank.nonFinite, &nonFinite, 1, MPI_LONG_LONG, MPI_SUM, kHost, MPI_COMM_WORLD));

    // The host's camera and transfer function, from the options and the volume.
    Camera baseCamera;
    TransferFunction tf;
    int status = 1;
    if (isHost) {
        try {
            if (nonFinite > 0)
                logWarning(fmt(host.options.volume, ": ", nonFinite,
                               " non-finite voxels (NaN/Inf) are treated as transparent"));
            if (!host.tfGiven) {
                double lo = -globalRange[0], hi = globalRange[1];
                if (!(lo < hi)) hi = lo + 1.0;
                host.tfSpec.name = "grey ramp";
                host.tfSpec.colors = {{lo, glm::dvec3(0.0)}, {hi, glm::dvec3(1.0)}};
            }
            tf = TransferFunction(host.tfSpec);
            baseCamera =
                resetCamera(host.volume.worldBox(), host.options.camera, host.options.cameraGiven);
            validateCamera(baseCamera, "camera");
            status = 0;
        } catch (const Error& e) {
            logError(e.what());
        }
    }

    // 3. The frame loop. The host broadcasts each frame's parameters; Quit or Abort ends it.
    const int renderRanks = world.size() == 1 ? 1 : world.size() - 1;
    std::vector<FrameStats> frames;
    std::vector<float> tableBytes;
    // Every rank's frame for the compositing engine (rgba32f, + depth), the host's included, in
    // the node's shared window: render ranks of one node composite in place and the last round
    // writes into the host's frame, which the gather then only completes. Made again (all ranks
    // alike, from the broadcast parameters) when the size or the depth layout changes.
    // `render --no-shared`: no window, every round and the gather by message.
    comp::Frame composited;
    std::unique_ptr<comp::SharedFrames> shared;
    bool haveFrame = false;
    int frame = 0;
    int exitCode = 0;
    for (;;) {
        const auto frameStart = Clock::now();
        const double cpuStart = processCpuSeconds();
        RankFrameTimes rankTimes;
        PhaseTimes& times = rankTimes.phases;
        times.fill(std::numeric_limits<double>::quiet_NaN());

        // Take input and update parameters (host), then broadcast them.
        RenderParams params;
        std::vector<glm::vec4> table;
        if (isHost) {
            if (status != 0) {
                params.command = FrameCommand::Abort;
            } else if (frame >= host.options.frames) {
                params.command = FrameCommand::Quit;
            } else {
                params = frameParams(host, baseCamera, tf, frame);
                table = tf.table();
            }
        }
        auto t = Clock::now();
        world.broadcast(&params, sizeof params, kHost);
        if (params.command != FrameCommand::Render) {
            exitCode = params.command == FrameCommand::Quit ? 0 : 1;
            break;
        }
        table.resize(TransferFunction::kTableSize);
        world.broadcast(table.data(), table.size() * sizeof(glm::vec4), kHost);
        times[kBroadcast] = secondsSince(t);
        if (!haveFrame || composited.width != params.width || composited.height != params.height ||
            composited.depth.empty() == params.withDepth) {
            shared.reset();
            const std::size_t pixels = static_cast<std::size_t>(params.width) * params.height;
            composited = comp::Frame{};
            composited.format = comp::PixelFormat::Rgba32f;
            composited.width = params.width, composited.height = params.height;
            composited.color.assign(pixels * 16, 0);
            composited.depth.assign(params.withDepth ? pixels : 0, kNoDepth);
            if (setup.sharedFrames)
                shared = std::make_unique<comp::SharedFrames>(world, composited);
            haveFrame = true;
        }

        // Render this rank's brick, then composite in visibility order: binary swap with the
        // k-d tree's deepest siblings folded first, active rectangles only.
        comp::CompositeResult piece;
        if (isRenderRank) {
            t = Clock::now();
            const TransferFunction frameTf(params.tfRangeMin, params.tfRangeMax, table);
            node::BrickImage brick = rank.renderer->render(params, frameTf);
            times[kRender] = secondsSince(t);

            t = Clock::now();
            const CameraFrame camera =
                cameraFrame(params.camera, double(params.width) / params.height);
            const std::vector<int> order =
                rank.tree->visibilityOrder(camera, rank.volume.origin, rank.volume.spacing);
            if (frame == 0 && !setup.dumpDir.empty())
                dumpBrickImage(setup.dumpDir, *renderComm, brick, order);
            comp::copyInto(brick.image, brick.rect, composited);
            comp::CompositeOptions co;
            co.shared = shared.get();
            co.deliverTo = shared ? kHost : -1;
            piece = comp::composite(*renderComm, composited, order, rank.folds, co);
            times[kComposite] = secondsSince(t);
        }

        // Deliver: the host gathers the pieces into its frame and writes the image.
        t = Clock::now();
        comp::gatherInPlace(world, kHost, piece, composited, shared.get());
        const Image image = isHost ? comp::toImage(composited) : Image();
        times[kGather] = secondsSince(t);
        if (isHost) {
            t = Clock::now();
            try {
                WriteOptions w;
                w.background = host.options.background;
                w.exrPixel = host.options.exrPixel;
                w.exrDepth = host.options.depth;
                writeImage(framePath(host.options.out, frame, host.options.frames), image, w);
            } catch (const Error& e) {
                logError(e.what());
                status = 1;
            }
            times[kWrite] = secondsSince(t);
        }

        // Record timings: min/median/max over ranks, on the host, with each rank's CPU seconds.
        rankTimes.cpuSeconds = processCpuSeconds() - cpuStart;
        std::vector<RankFrameTimes> all(isHost ? world.size() : 0);
        KDSWAP_MPI(MPI_Gather(&rankTimes, kPhaseCount + 1, MPI_DOUBLE, all.data(), kPhaseCount + 1,
                              MPI_DOUBLE, kHost, MPI_COMM_WORLD));
        if (isHost) {
            frames.push_back(summarise(frame, secondsSince(frameStart), all));
            if (!host.options.quiet) logInfo(formatFrameLine(frames.back()));
        }
        ++frame;
    }

    if (isHost && exitCode == 0) {
        logInfo(formatRunSummary(frames));
        if (!host.options.stats.empty()) {
            try {
                writeStatsJson(host.options.stats, frames,
                               runMetadata(host, world.size(), renderRanks));
            } catch (const Error& e) {
                logError(e.what());
                exitCode = 1;
            }
        }
    }
    shared.reset();  // collective: every rank left the loop on the same broadcast
    rank.renderer.reset();
    if (renderHandle != MPI_COMM_NULL) MPI_Comm_free(&renderHandle);
    MPI_Finalize();
    return exitCode;
}

}  // namespace kdswap::host
