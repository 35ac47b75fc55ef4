// One rank's timings of one frame: wall seconds per phase and the CPU seconds its process used.
// Every rank measures its own; the host gathers them (host/stats.h summarises and reports).
#pragma once

#include <array>

namespace kdswap {

enum Phase { kBroadcast = 0, kRender, kComposite, kGather, kWrite, kPhaseCount };

// One rank's seconds per phase; NaN for phases the rank does not take part in.
using PhaseTimes = std::array<double, kPhaseCount>;

// Gathered as kPhaseCount + 4 doubles per rank.
struct RankFrameTimes {
    PhaseTimes phases;
    double cpuSeconds = 0.0;
    // The composite's rounds this rank took part in, by the way they went: read in place from
    // the node's shared window, or by messages (a partner on another node, or --no-shared).
    double roundsInPlace = 0.0;
    double roundsByMessage = 0.0;
    double peakMemoryBytes = 0.0;  // the process's peak resident memory so far (VmHWM)
};
static_assert(sizeof(RankFrameTimes) == (kPhaseCount + 4) * sizeof(double),
              "RankFrameTimes is gathered as plain doubles");

// "broadcast", "render", "composite", "gather", "write".
const char* phaseName(int phase);

// This process's CPU seconds so far, all threads (CLOCK_PROCESS_CPUTIME_ID).
double processCpuSeconds();

// This process's peak resident memory in bytes (its VmHWM, from getrusage's ru_maxrss); 0 where
// unknown.
double peakResidentBytes();

}  // namespace kdswap
