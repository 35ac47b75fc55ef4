// Per-phase frame timings: each rank measures its phases, the host gathers them and reports
// min/median/max over the ranks that take part in each phase, on stdout and as JSON
// ({"frames": [{"frame": 0, "total_s": 0.41, "phases": {"render": {"min", "median", "max"}},
// "cpu_s": {"min", "median", "max", "sum"}, "rounds": {"in_place", "messages"},
// "peak_memory_mib": {"min", "median", "max"}}], "peak_memory_mib_by_rank": [...]}). The CPU
// seconds are each process's CLOCK_PROCESS_CPUTIME_ID over the frame, so they include llvmpipe's
// worker threads: on an oversubscribed machine they show the work a rank did where wall times only
// show the sharing.
#pragma once

#include <array>
#include <cstddef>
#include <deque>
#include <string>
#include <vector>

#include "src/frame_times.h"

namespace kdswap::host {

struct PhaseSummary {
    double min = 0.0;
    double median = 0.0;
    double max = 0.0;
    int ranks = 0;  // ranks that took part
};

// CPU seconds over every rank of the world (the host included).
struct CpuSummary {
    double min = 0.0;
    double median = 0.0;
    double max = 0.0;
    double sum = 0.0;
};

struct FrameStats {
    int frame = 0;
    double totalSeconds = 0.0;  // the host's wall time for the whole frame
    std::array<PhaseSummary, kPhaseCount> phases;
    CpuSummary cpu;  // zero when only phase times were summarised
    // The composite's rounds summed over the render ranks, by path: read in place in the
    // node's shared window, or by messages (off the node, or --no-shared).
    int roundsInPlace = 0;
    int roundsByMessage = 0;
    std::vector<double> peakMemoryBytes;  // each world rank's VmHWM after the frame
};

// Summarises the per-rank times (NaN entries are skipped).
FrameStats summarise(int frame, double totalSeconds, const std::vector<PhaseTimes>& perRank);
// The same, plus each rank's CPU seconds.
FrameStats summarise(int frame, double totalSeconds, const std::vector<RankFrameTimes>& perRank);

// "frame 3  0.412 s  broadcast 0.000/0.000/0.000  render 0.20/0.25/0.31 ..." (min/median/max).
std::string formatFrameLine(const FrameStats& stats);

// The frames' stats the host keeps over a run: every frame's when --stats is to write them
// all, otherwise only the last kSummaryFrames, over which the closing summary's medians are
// taken, so that an interactive session of hours holds a bounded history (each frame's stats
// take ~300 bytes: 30 MB over an hour at 30 frames a second, found by scripts/soak.sh; the
// window holds 300 KB).
class FrameHistory {
  public:
    static constexpr std::size_t kSummaryFrames = 1000;

    explicit FrameHistory(bool keepAll) : keepAll_(keepAll) {}
    void add(FrameStats stats);
    long long count() const { return count_; }  // every frame added
    const FrameStats& last() const { return kept_.back(); }
    const std::deque<FrameStats>& kept() const { return kept_; }  // all, or the last ones

  private:
    bool keepAll_;
    long long count_ = 0;
    std::deque<FrameStats> kept_;
};

// Writes every frame as JSON (via a temporary file renamed into place), with run metadata;
// `history` must hold every frame added (a FrameHistory(true)).
void writeStatsJson(const std::string& path, const FrameHistory& history,
                    const std::string& metadataJson);

// "N frames, median total ..." over the kept frames, each phase's median of its per-rank
// medians (for the closing summary line; it says so when the medians are over the last ones).
std::string formatRunSummary(const FrameHistory& history);

}  // namespace kdswap::host
