// The frame watchdog's reports and waits (see frame_watch.h).
#include "session/frame_watch.h"

#include <algorithm>
#include <string>

#include "src/clock.h"
#include "src/log.h"

namespace kdswap::session {

namespace {
constexpr int kTagProgress = 9100;
// The reports, in the order each render rank sends them in a frame.
const int kReports[kFrameReports] = {0, 1, 2, 3, 4, 5};
}  // namespace

void reportProgress(const comp::Communicator& world, int host, int report,
                    comp::Requests& requests) {
    world.isend(&kReports[report], sizeof(int), host, kTagProgress, requests);
}

FrameWatch::FrameWatch(const comp::Communicator& world, int host, int frame, double seconds)
    : world_(world), host_(host), frame_(frame), seconds_(seconds) {
    deadline_ = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    for (int r = 0; r < world.size(); ++r)
        if (r != host) ranks_.push_back(r);
    got_.assign(kFrameReports * ranks_.size(), -1);
    for (std::size_t k = 0; k < ranks_.size(); ++k)
        world.irecv(&got_[kFrameReports * k], sizeof(int), ranks_[k], kTagProgress, byReport_[0]);
}

void FrameWatch::expectFrame() {
    // Report n of every rank, posted in the order each rank sends them.
    for (std::size_t k = 0; k < ranks_.size(); ++k)
        for (int n = 1; n < kFrameReports; ++n)
            world_.irecv(&got_[kFrameReports * k + static_cast<std::size_t>(n)], sizeof(int),
                         ranks_[k], kTagProgress, byReport_[static_cast<std::size_t>(n)]);
}

double FrameWatch::secondsLeft() const {
    if (seconds_ <= 0) return 0.0;
    const double left =
        std::chrono::duration<double>(deadline_ - std::chrono::steady_clock::now()).count();
    return std::max(left, 1e-3);
}

void FrameWatch::await(int count) {
    for (; awaited_ < count; ++awaited_) {
        comp::Requests& r = byReport_[static_cast<std::size_t>(awaited_)];
        if (seconds_ <= 0) {
            r.wait();
            continue;
        }
        std::vector<bool> done;
        if (r.waitFor(secondsLeft(), &done)) continue;
        // The earliest report some rank has not sent: those ranks stopped first.
        std::vector<int> missing;
        for (std::size_t k = 0; k < ranks_.size(); ++k)
            if (!done[k]) missing.push_back(ranks_[k]);
        late(awaited_, missing);
    }
}

void FrameWatch::broadcastLate() {
    await(1);  // names the ranks that never came to the broadcast
    late(1, {});
}

void FrameWatch::late(int report, const std::vector<int>& ranks) {
    std::string names;
    for (int r : ranks) names += (names.empty() ? "" : ", ") + std::to_string(r);
    const char* what = report == 0   ? "take the frame's parameters"
                       : report <= 2 ? "finish rendering"
                       : report <= 4 ? "finish compositing"
                                     : "come to the gather";
    logError(fmt("frame ", frame_, ": ",
                 ranks.empty() ? std::string("a render rank")
                               : fmt("render rank", ranks.size() > 1 ? "s " : " ", names),
                 " did not ", what, " within ", seconds_,
                 " s (--frame-timeout); ending every rank"));
    world_.abort(1);
}

}  // namespace kdswap::session
