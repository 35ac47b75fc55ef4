// The collectives of a run, in the order every rank makes them: the host (host/frame_loop.cpp)
// from its side, the render ranks (node::runRenderLoop) from theirs. Nothing here knows GL;
// the bricks a rank renders are a session::RankBricks.
//
// Start:   the setup message (host/setup.h) → makeBricks → summarizeVolumes.
// A frame: exchangeFrame (the frame message) → FrameBuffers::prepare → the render ranks'
//          RankBricks::renderAndComposite (their composite) → finishFrame (the gather onto the
//          host, the agreement on success, the timings).
// A load (FrameCommand::Load, after exchangeFrame): loadBricks (the new setup, makeBricks,
//          summarizeVolumes).
// Beside them, non-blocking: each render rank's progress reports to the host's watchdog
// (session/frame_watch.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "compositor/communicator.h"
#include "compositor/strategies.h"
#include "session/brick_setup.h"
#include "session/frame_buffers.h"
#include "session/frame_watch.h"
#include "session/rank_bricks.h"
#include "session/volume_summary.h"
#include "src/frame_message.h"
#include "src/frame_times.h"

namespace kdswap::session {

// `root` sends `bytes` (its size first) and every rank of `comm` returns with them.
void broadcastBytes(const comp::Communicator& comm, std::vector<char>& bytes, int root);

// What each rank sent and received of the frames' tables, kept by its loop across frames: a
// table unchanged since the last exchange travels as a few bytes (src/frame_message.h).
struct FrameTables {
    TableCache sent, received;
};

// The host broadcasts `message` (ignored elsewhere); every rank of `world` returns it as
// decoded, or an Abort (the host logging why) when the bytes do not decode. On the host,
// `watch` bounds the broadcast's wait.
FrameMessage exchangeFrame(const comp::Communicator& world, int host, const FrameMessage& message,
                           FrameTables& tables, FrameWatch* watch = nullptr);

// A frame's closing collectives, on every rank of `world` alike: the pieces go into the host's
// frame (comp::gatherInPlace, timed into times' gather phase), all agree on success (the first
// failure's message printed once, by the host), then the timings reach the host (`all`:
// world.size() entries there, ignored elsewhere). Returns whether every rank succeeded.
bool finishFrame(const comp::Communicator& world, int host, const comp::CompositeResult& piece,
                 FrameBuffers& buffers, const std::string& failure, RankFrameTimes times,
                 std::vector<RankFrameTimes>* all);

// Collective over `world`: the render ranks (`factory` given) drop their bricks and make
// `setup`'s (unless `mine`, a failure this rank already had, is set); all agree on success: the
// host logs the first failure, or gets it in `failure` when given. False: no rank has bricks.
bool makeBricks(const comp::Communicator& world, int host, const BrickFactory* factory,
                std::unique_ptr<RankBricks>& bricks, const BrickSetup& setup, std::string mine = {},
                std::string* failure = nullptr);

// FrameCommand::Load, on every rank of `world` alike after the frame message: the host's
// `setup` reaches every rank (set there, read elsewhere); the render ranks (`factory` given)
// drop their bricks and make the new ones; all agree on success, the host getting the first
// failure in `failure`; then all bring the volumes' summary together into `summary`. A failed
// load leaves the render ranks without bricks: the host then loads the session's own again, or
// ends the run.
bool loadBricks(const comp::Communicator& world, int host, const BrickFactory* factory,
                std::unique_ptr<RankBricks>& bricks, BrickSetup& setup, std::string* failure,
                std::vector<VolumeSummary>* summary);

}  // namespace kdswap::session
