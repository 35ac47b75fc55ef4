// One rank's timings of one frame: wall seconds per phase and the CPU seconds its process used.
// Every rank measures its own; the host gathers them (host/stats.h summarises and reports).
#pragma once

#include <array>

namespace kdswap {

enum Phase { kBroadcast = 0, kRender, kComposite, kGather, kWrite, kPhaseCount };

// One rank's seconds per phase; NaN for phases the rank does not take part in.
using PhaseTimes = std::array<double, kPhaseCount>;

// Gathered as kPhaseCount + 1 doubles per rank.
struct RankFrameTimes {
    PhaseTimes phases;
    double cpuSeconds = 0.0;
};
static_assert(sizeof(RankFrameTimes) == (kPhaseCount + 1) * sizeof(double),
              "RankFrameTimes is gathered as plain doubles");

// "broadcast", "render", "composite", "gather", "write".
const char* phaseName(int phase);

// This process's CPU seconds so far, all threads (CLOCK_PROCESS_CPUTIME_ID).
double processCpuSeconds();

}  // namespace kdswap
