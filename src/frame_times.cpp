// The process CPU clock for per-frame timings.
#include "src/frame_times.h"

#include <time.h>

namespace kdswap {

const char* phaseName(int phase) {
    static const char* names[kPhaseCount] = {"broadcast", "render", "composite", "gather", "write"};
    return names[phase];
}

double processCpuSeconds() {
    timespec t{};
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0.0;
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace kdswap
