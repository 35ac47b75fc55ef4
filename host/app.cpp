// The kdswap program from MPI's start to its end (session::MpiRuntime): rank 0 is the host
// (host/setup.h, host/frame_loop.h) and ranks 1..N render (node/render_rank.h); a single process
// does both. Failures are agreed on at every phase boundary — after setup, after the bricks are
// loaded, after every frame, after the last one — so every rank ends with the same exit code and
// none waits in a collective for a rank that gave up.
#include "host/app.h"

#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "compositor/agreement.h"
#include "compositor/communicator.h"
#include "host/batch_source.h"
#include "host/bench_composite.h"
#include "host/bench_render.h"
#include "host/control_source.h"
#include "host/frame_loop.h"
#include "host/setup.h"
#include "host/stop_signals.h"
#include "host/streamlines_command.h"
#include "host/viewer_source.h"
#include "host/window_source.h"
#include "node/render_rank.h"
#include "session/frame_protocol.h"
#include "session/mpi_runtime.h"
#include "src/clock.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

// The viewer's page: host/web/viewer.html of the source tree, or $KDSWAP_WEB/viewer.html.
std::string viewerPage() {
    const char* dir = std::getenv("KDSWAP_WEB");
    return std::string(dir ? dir : KDSWAP_WEB_DIR) + "/viewer.html";
}

// Cores this process may run on (mpirun's binding shows here).
int usableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
    return std::max(1, CPU_COUNT(&set));
}

}  // namespace

int run(int argc, char** argv) {
    // `kdswap bench ...` is its own program (host/bench_composite.cpp): every rank composites.
    if (argc > 2 && std::string(argv[1]) == "bench" && std::string(argv[2]) == "render")
        return runBenchRender(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "bench") return runBench(argc, argv);
    // `kdswap streamlines ...` too: every rank traces (host/streamlines_command.cpp).
    if (argc > 1 && std::string(argv[1]) == "streamlines") return runStreamlines(argc, argv);
    session::MpiRuntime mpi(argc, argv);
    const comp::Communicator& world = mpi.world();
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
        setupBytes = encodeSetup(setup);
    }
    session::broadcastBytes(world, setupBytes, kHost);
    setup = decodeSetup(setupBytes);
    if (setup.status != kSetupRender) {
        return setup.status == kSetupExit ? setup.exitCode : 1;
    }
    // Ctrl-C (or SIGTERM) reaches every rank; only the host acts, at a frame boundary.
    if (isHost)
        installStopHandlers();
    else
        ignoreStopSignals();

    // 2. Render ranks read and resample their bricks; all ranks agree on success.
    const comp::Communicator* renderComm = mpi.split(isRenderRank);
    std::optional<session::BrickFactory> factory;
    std::unique_ptr<session::RankBricks> rank;
    const auto loadStarted = Clock::now();
    if (renderComm) {
        factory = node::renderRankFactory(*renderComm);
        node::setRenderThreads(std::max(1, usableCores() / session::ranksOnThisNode(*renderComm)));
    }
    const session::BrickFactory* makes = factory ? &*factory : nullptr;
    int exitCode = 1;
    if (session::makeBricks(world, kHost, makes, rank, setup.brick)) {
        const double loadSeconds = secondsSince(loadStarted);
        std::vector<VolumeData> data =
            session::summarizeVolumes(world, kHost, rank.get(), setup.brick);
        const int volumes = static_cast<int>(data.size());

        // 3. The frames: the host drives, the render ranks follow its messages.
        session::FrameBuffers buffers(setup.sharedFrames, setup.halfMessages);
        std::string lastFailure;
        if (isHost) {
            int status = 1;
            Session session;
            std::unique_ptr<FrameSource> source;
            try {
                for (int i = 0; i < volumes; ++i)
                    if (data[static_cast<std::size_t>(i)].nonFinite > 0)
                        logWarning(fmt(host.options.volumes[i].volume, ": ",
                                       data[static_cast<std::size_t>(i)].nonFinite,
                                       " non-finite voxels (NaN/Inf) are treated as transparent"));
                session.scene = resolveScene(host, data);
                session.host = std::move(host);
                session.data = std::move(data);
                session.brick = setup.brick;
                session.loadSeconds = loadSeconds;
                // Batch frames, or the commands of a control stream, the viewer or the window.
                const RenderOptions& o = session.host.options;
                if (o.serve)
                    source = std::make_unique<ViewerSource>(
                        ServeOptions{o.bind, o.port, o.exitWhenIdle}, viewerPage());
                else if (!o.control.empty())
                    source = std::make_unique<ControlSource>(o.control);
                else if (o.window)
                    source = std::make_unique<WindowSource>(o);
                else
                    source = std::make_unique<BatchSource>();
                status = 0;
            } catch (const Error& e) {
                logError(e.what());
                source = std::make_unique<BatchSource>();
            }
            exitCode =
                runHostLoop(world, session, *source, rank, makes, buffers, status, &lastFailure);
        } else {
            exitCode = node::runRenderLoop(world, kHost, *renderComm, rank, buffers);
        }
        // After the last frame (the host writes --stats): one verdict for every rank.
        if (exitCode == 0 && !comp::agreeOnSuccess(world, kHost, lastFailure)) exitCode = 1;
        buffers.release();  // collective: every rank left the loop on the same message
    }
    rank.reset();
    return exitCode;
}

}  // namespace kdswap::host
