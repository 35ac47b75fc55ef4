// Per-phase frame timings: each rank measures its phases, the host gathers them and reports
// min/median/max over the ranks that take part in each phase, on stdout and as JSON
// ({"frames": [{"frame": 0, "total_s": 0.41, "phases": {"render": {"min", "median", "max"}}}]}).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace kdswap::host {

enum Phase { kBroadcast = 0, kRender, kComposite, kGather, kWrite, kPhaseCount };
const char* phaseName(int phase);

// One rank's seconds per phase; NaN for phases the rank does not take part in.
using PhaseTimes = std::array<double, kPhaseCount>;

struct PhaseSummary {
    double min = 0.0;
    double median = 0.0;
    double max = 0.0;
    int ranks = 0;  // ranks that took part
};

struct FrameStats {
    int frame = 0;
    double totalSeconds = 0.0;  // the host's wall time for the whole frame
    std::array<PhaseSummary, kPhaseCount> phases;
};

// Summarises the per-rank times (NaN entries are skipped).
FrameStats summarise(int frame, double totalSeconds, const std::vector<PhaseTimes>& perRank);

// "frame 3  0.412 s  broadcast 0.000/0.000/0.000  render 0.20/0.25/0.31 ..." (min/median/max).
std::string formatFrameLine(const FrameStats& stats);

// Writes all frames as JSON (via a temporary file renamed into place), with run metadata.
void writeStatsJson(const std::string& path, const std::vector<FrameStats>& frames,
                    const std::string& metadataJson);

// Median over frames of each phase's median (for the closing summary line).
std::string formatRunSummary(const std::vector<FrameStats>& frames);

}  // namespace kdswap::host
