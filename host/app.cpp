// The kdswap program from MPI_Init to MPI_Finalize: rank 0 is the host (host/setup.h,
// host/frame_loop.h) and ranks 1..N render (node/render_rank.h); a single process does both.
// Failures are agreed on at every phase boundary — after setup, after the bricks are loaded,
// after every frame, after the last one — so every rank ends with the same exit code and none
// waits in a collective for a rank that gave up.
#include "host/app.h"

#include <mpi.h>
#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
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
#include "host/viewer_source.h"
#include "host/window_source.h"
#include "node/render_rank.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

// The viewer's page: host/web/viewer.html of the source tree, or $KDSWAP_WEB/viewer.html.
std::string viewerPage() {
    const char* dir = std::getenv("KDSWAP_WEB");
    return std::string(dir ? dir : KDSWAP_WEB_DIR) + "/viewer.html";
}

void broadcastBytes(const comp::Communicator& comm, std::vector<char>& bytes, int root) {
    std::uint64_t size = bytes.size();
    comm.broadcast(&size, sizeof size, root);
    bytes.resize(size);
    if (size) comm.broadcast(bytes.data(), size, root);
}

// Cores this process may run on (mpirun's binding shows here).
int usableCores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
    return std::max(1, CPU_COUNT(&set));
}

// Ranks of this node among the render ranks, for each one's share of the cores.
int localRenderRanks(MPI_Comm renderComm) {
    MPI_Comm local = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split_type(renderComm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local));
    int n = 1;
    KDSWAP_MPI(MPI_Comm_size(local, &n));
    KDSWAP_MPI(MPI_Comm_free(&local));
    return n;
}

}  // namespace

int run(int argc, char** argv) {
    // Ranks waiting in MPI yield the core instead of spinning: on a workstation the host and
    // render ranks share cores with llvmpipe's threads, and oversubscribed benchmark ranks
    // share them with each other. (Open MPI reads this at MPI_Init; a user's setting wins.)
    setenv("OMPI_MCA_mpi_yield_when_idle", "1", 0);
    // `kdswap bench ...` is its own program (host/bench_composite.cpp): every rank composites.
    if (argc > 2 && std::string(argv[1]) == "bench" && std::string(argv[2]) == "render")
        return runBenchRender(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "bench") return runBench(argc, argv);
    // The host's control stream reads on a thread of its own; only the main thread calls MPI.
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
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
        setupBytes = encodeSetup(setup);
    }
    broadcastBytes(world, setupBytes, kHost);
    setup = decodeSetup(setupBytes);
    if (setup.status != kSetupRender) {
        MPI_Finalize();
        return setup.status == kSetupExit ? setup.exitCode : 1;
    }
    // Ctrl-C (or SIGTERM) reaches every rank; only the host acts, at a frame boundary.
    if (isHost)
        installStopHandlers();
    else
        ignoreStopSignals();

    // 2. Render ranks read and resample their bricks; all ranks agree on success.
    MPI_Comm renderHandle = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split(MPI_COMM_WORLD, isRenderRank ? 0 : MPI_UNDEFINED, world.rank(),
                              &renderHandle));
    std::optional<comp::Communicator> renderComm;
    std::unique_ptr<node::RenderRank> rank;
    const auto loadStarted = std::chrono::steady_clock::now();
    if (isRenderRank) {
        renderComm.emplace(renderHandle);
        node::setRenderThreads(std::max(1, usableCores() / localRenderRanks(renderHandle)));
    }
    int exitCode = 1;
    if (node::makeRenderRank(world, kHost, renderComm ? &*renderComm : nullptr, rank,
                             setup.brick)) {
        const double loadSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loadStarted).count();
        std::vector<VolumeData> data =
            node::summarizeVolumes(world, kHost, rank.get(), setup.brick);
        const int volumes = static_cast<int>(data.size());

        // 3. The frames: the host drives, the render ranks follow its messages.
        node::FrameBuffers buffers(setup.sharedFrames, setup.halfMessages);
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
                runHostLoop(world, session, *source, rank, renderComm ? &*renderComm : nullptr,
                            buffers, status, &lastFailure);
        } else {
            exitCode = node::runRenderLoop(world, kHost, *renderComm, rank, buffers);
        }
        // After the last frame (the host writes --stats): one verdict for every rank.
        if (exitCode == 0 && !comp::agreeOnSuccess(world, kHost, lastFailure)) exitCode = 1;
        buffers.release();  // collective: every rank left the loop on the same message
    }
    rank.reset();
    if (renderHandle != MPI_COMM_NULL) MPI_Comm_free(&renderHandle);
    MPI_Finalize();
    return exitCode;
}

}  // namespace kdswap::host
