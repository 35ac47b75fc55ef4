// The run's collectives (see frame_protocol.h).
#include "session/frame_protocol.h"

#include <cstdint>

#include "compositor/agreement.h"
#include "compositor/gather.h"
#include "src/clock.h"
#include "src/log.h"
#include "src/memory_limit.h"

namespace kdswap::session {
namespace {

// The host's side, bounded by the frame's watch.
void broadcastBytesWatched(const comp::Communicator& comm, std::vector<char>& bytes, int root,
                           FrameWatch& watch) {
    std::uint64_t size = bytes.size();
    if (!comm.broadcastWithin(&size, sizeof size, root, watch.secondsLeft())) watch.broadcastLate();
    if (size && !comm.broadcastWithin(bytes.data(), size, root, watch.secondsLeft()))
        watch.broadcastLate();
}

}  // namespace

void broadcastBytes(const comp::Communicator& comm, std::vector<char>& bytes, int root) {
    std::uint64_t size = bytes.size();
    comm.broadcast(&size, sizeof size, root);
    bytes.resize(size);
    if (size) comm.broadcast(bytes.data(), size, root);
}

FrameMessage exchangeFrame(const comp::Communicator& world, int host, const FrameMessage& message,
                           FrameTables& tables, FrameWatch* watch) {
    std::vector<char> bytes;
    if (world.rank() == host) bytes = encodeFrame(message, &tables.sent);
    if (watch)
        broadcastBytesWatched(world, bytes, host, *watch);
    else
        broadcastBytes(world, bytes, host);
    try {
        return decodeFrame(bytes, &tables.received);
    } catch (const Error& e) {
        // Every rank holds the same bytes, so every rank ends here: all stop, the host says why.
        if (world.rank() == host) logError(e.what());
        FrameMessage abort;
        abort.params.command = FrameCommand::Abort;
        return abort;
    }
}

bool finishFrame(const comp::Communicator& world, int host, const comp::CompositeResult& piece,
                 FrameBuffers& buffers, const std::string& failure, RankFrameTimes times,
                 std::vector<RankFrameTimes>* all) {
    const auto t = Clock::now();
    comp::gatherInPlace(world, host, piece, buffers.frame(), buffers.shared(),
                        buffers.halfMessages());
    times.phases[kGather] = secondsSince(t);
    times.peakMemoryBytes = peakResidentBytes();
    const bool ok = comp::agreeOnSuccess(world, host, failure);
    if (world.rank() == host) all->resize(world.size());
    world.gather(&times, sizeof times, world.rank() == host ? all->data() : nullptr, host);
    return ok;
}

bool makeBricks(const comp::Communicator& world, int host, const BrickFactory* factory,
                std::unique_ptr<RankBricks>& bricks, const BrickSetup& setup, std::string mine,
                std::string* failure) {
    if (factory) {
        bricks.reset();  // the old bricks go first: both at once might not fit
        if (mine.empty()) {
            try {
                bricks = (*factory)(setup);
            } catch (const Error& e) {
                mine = e.what();
            } catch (const PeerFailed&) {
                bricks.reset();  // another render rank failed: its message is the one reported
            }
        }
    }
    const bool loaded = comp::agreeOnSuccess(world, host, mine, failure);
    if (!loaded) bricks.reset();
    return loaded;
}

bool loadBricks(const comp::Communicator& world, int host, const BrickFactory* factory,
                std::unique_ptr<RankBricks>& bricks, BrickSetup& setup, std::string* failure,
                std::vector<VolumeSummary>* summary) {
    std::vector<char> bytes;
    if (world.rank() == host) bytes = encodeBrickSetup(setup);
    broadcastBytes(world, bytes, host);
    std::string mine;
    try {
        setup = decodeBrickSetup(bytes);
    } catch (const Error& e) {
        mine = e.what();  // the same bytes everywhere: every rank fails alike
    }
    if (!makeBricks(world, host, factory, bricks, setup, mine, failure)) return false;
    *summary = summarizeVolumes(world, host, bricks.get(), setup);
    return true;
}

}  // namespace kdswap::session
