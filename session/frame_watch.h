// The host's frame watchdog (--frame-timeout). Every render rank tells the host, each loop,
// that it waits for the frame's message, and then when it begins and ends rendering and
// compositing and when it begins the gather (reportProgress: kFrameReports ints in that order,
// non-blocking). The host's FrameWatch waits for them at most `seconds` from the frame's start.
// When some do not come, the ranks that sent the fewest are those that stopped (the others wait
// for them in a collective: the occlusion pass, the composite): the host names them and the
// phase, and ends every rank (MPI_Abort, exit 1).
#pragma once

#include <array>
#include <chrono>
#include <vector>

#include "compositor/communicator.h"

namespace kdswap::session {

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

}  // namespace kdswap::session
