// The host's side of every frame (see frame_loop.h).
#include "host/frame_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "host/frame_source.h"
#include "host/stats.h"
#include "host/stop_signals.h"
#include "src/clock.h"
#include "src/fault_injection.h"
#include "src/log.h"
#include "src/projection.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

std::string runMetadata(const Session& session, int worldSize, int renderRanks) {
    const HostState& s = session.host;
    const RenderOptions& o = s.options;
    nlohmann::json meta = {
        {"ranks", worldSize},
        {"render_ranks", renderRanks},
        {"volume", o.first().volume},
        {"dims", {s.volume.dims.x, s.volume.dims.y, s.volume.dims.z}},
        {"size", {o.width, o.height}},
        {"brick_res",
         o.brickRes.native ? nlohmann::json("native") : nlohmann::json(o.brickRes.res)},
        {"compositing", o.sharedFrames ? "shared window" : "messages"},
        {"method", methodName(o.method)},
        {"classification", classificationName(o.classification)},
        {"projection", projectionName(o.first().style.projection)},
        {"shading", shadingName(o.first().style.shading)},
        {"load_s", session.loadSeconds},
    };
    return meta.dump();
}

}  // namespace

namespace {

// A source's Load: the new scene's bricks on every render rank and the session made of them;
// when they do not load, or the scene does not resolve with their data, the session's own
// bricks are loaded again (false: those failed too, and the run ends). The source hears how it
// went.
bool loadScene(const comp::Communicator& world, Session& session, FrameSource& source,
               std::unique_ptr<session::RankBricks>& local,
               const session::BrickFactory* localFactory, session::FrameTables& tables) {
    FrameSource::Load load = source.takeLoad();
    std::string error;
    std::vector<VolumeData> data;
    const auto started = Clock::now();
    if (session::loadBricks(world, kHost, localFactory, local, load.brick, &error, &data)) {
        try {
            Scene scene = resolveScene(load.host, data);
            session = Session{std::move(load.host), std::move(scene), std::move(data), load.brick,
                              secondsSince(started)};
            source.loaded(session, {});
            return true;
        } catch (const Error& e) {
            error = e.what();
        }
    }
    FrameMessage again;
    again.params.command = FrameCommand::Load;
    session::FrameWatch ready(world, kHost, -1,
                              0.0);  // the render ranks' report at their loop's top
    session::exchangeFrame(world, kHost, again, tables);
    std::string restore;
    if (!session::loadBricks(world, kHost, localFactory, local, session.brick, &restore, &data)) {
        logError(fmt("load_scene: ", error,
                     "; the session's own volumes did not load again: ", restore));
        return false;
    }
    source.loaded(session, error);
    return true;
}

}  // namespace

int runHostLoop(const comp::Communicator& world, Session& session, FrameSource& source,
                std::unique_ptr<session::RankBricks>& local,
                const session::BrickFactory* localFactory, session::FrameBuffers& buffers,
                int status, std::string* lastFailure) {
    const int renderRanks = world.size() == 1 ? 1 : world.size() - 1;
    // Every frame's stats for --stats, else the last ones for the closing summary.
    FrameHistory frames(!session.host.options.stats.empty());
    session::FrameTables tables;
    int exitCode = 0;
    for (;;) {
        const double cpuStart = processCpuSeconds();
        RankFrameTimes times;
        times.phases.fill(std::numeric_limits<double>::quiet_NaN());

        // Take input, update the parameters, broadcast them with the tables.
        FrameMessage message;
        if (status != 0) {
            message.params.command = FrameCommand::Abort;
        } else if (std::optional<FrameMessage> next = source.next(session)) {
            message = std::move(*next);
        } else if (stopRequested() && !source.interactive()) {
            // An interrupted batch: every rank stops here and the run fails.
            logError(fmt("interrupted by ", stopSignalName(), " after ", frames.count(),
                         " complete frame", frames.count() == 1 ? "" : "s"));
            message.params.command = FrameCommand::Abort;
        } else {
            message.params.command = FrameCommand::Quit;
        }
        // The fault points of the tests (src/fault_injection.h), at frame `frames.count()`.
        const int frame = static_cast<int>(frames.count());
        const auto fault = [&](int phase) { return faultPoint(kHost, phase, frame); };
        if (message.params.command == FrameCommand::Render) {
            if (const std::string f = fault(kBroadcast); !f.empty()) {
                logError(f);
                message.params.command = FrameCommand::Abort;
            }
        }
        // The frame starts once its input is taken: an interactive source's wait for the user
        // is not the frame's time.
        const auto frameStart = Clock::now();
        auto t = frameStart;
        session::FrameWatch watch(world, kHost, frame, session.host.options.frameTimeout);
        message.params.command =
            session::exchangeFrame(world, kHost, message, tables, &watch).params.command;
        times.phases[kBroadcast] = secondsSince(t);
        if (message.params.command == FrameCommand::Load) {
            if (loadScene(world, session, source, local, localFactory, tables)) continue;
            exitCode = 1;
            break;
        }
        if (message.params.command != FrameCommand::Render) {
            exitCode = message.params.command == FrameCommand::Quit ? 0 : 1;
            break;
        }
        watch.expectFrame();
        buffers.prepare(world, message.params);

        // Render and composite (here only when the host is the one render rank).
        std::string failure;
        comp::CompositeResult piece;
        if (local) {
            session::PhaseHooks hooks;
            hooks.before = fault;
            piece = local->renderAndComposite(message, buffers, kHost, times, failure, hooks);
        } else {
            // The watchdog: each render rank's reports that it rendered and composited.
            watch.await(session::kFrameReports);
        }
        if (failure.empty()) failure = fault(kGather);

        // Deliver: the pieces into the host's frame, every rank agrees, timings come in.
        std::vector<RankFrameTimes> all;
        times.cpuSeconds = processCpuSeconds() - cpuStart;
        if (!session::finishFrame(world, kHost, piece, buffers, failure, times, &all)) {
            exitCode = 1;
            break;
        }
        t = Clock::now();
        comp::Frame& composited = buffers.frame();
        glm::vec4* pixels = reinterpret_cast<glm::vec4*>(composited.color.data());
        const std::size_t count = static_cast<std::size_t>(composited.width) * composited.height;
        if (message.params.fused &&
            message.params.layers[0].style.projection != Projection::Composite)
            classifyFusedProjected(message, pixels, count);
        else
            classifyProjected(message.params.layers[0].style.projection, pixels, count,
                              session.scene.tf);
        FrameStats stats = summarise(message.params.frame, secondsSince(frameStart), all);
        std::string error = fault(kWrite);
        if (error.empty()) error = source.deliver(session, message, composited, stats);
        if (!error.empty()) {
            logError(error);
            status = 1;
        }
        all[kHost].phases[kWrite] = secondsSince(t);
        all[kHost].cpuSeconds = processCpuSeconds() - cpuStart;
        frames.add(summarise(message.params.frame, secondsSince(frameStart), all));
        if (!session.host.options.quiet) logInfo(formatFrameLine(frames.last()));
    }

    const HostState& host = session.host;
    const RenderOptions& o = host.options;
    const std::string lastWrite = source.finish();
    if (exitCode == 0 && !lastWrite.empty()) *lastFailure = lastWrite;
    if (exitCode == 0 && lastWrite.empty()) {
        logInfo(fmt(formatRunSummary(frames), "; bricks loaded in ",
                    std::round(session.loadSeconds * 100.0) / 100.0, " s"));
        if (!o.stats.empty()) {
            try {
                writeStatsJson(o.stats, frames, runMetadata(session, world.size(), renderRanks));
            } catch (const Error& e) {
                *lastFailure = e.what();
            }
        }
    }
    return exitCode;
}

}  // namespace kdswap::host
