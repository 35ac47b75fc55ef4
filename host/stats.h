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

// Writes all frames as JSON (via a temporary file renamed into place), with run metadata.
void writeStatsJson(const std::string& path, const std::vector<FrameStats>& frames,
                    const std::string& metadataJson);

// Median over frames of each phase's median (for the closing summary line).
std::string formatRunSummary(const std::vector<FrameStats>& frames);

}  // namespace kdswap::host
