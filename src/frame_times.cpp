// The process CPU clock and peak memory for per-frame timings.
#include "src/frame_times.h"

#include <sys/resource.h>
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

double peakResidentBytes() {
    // ru_maxrss is the kernel's same high-water mark as VmHWM, in KiB: one system call where
    // parsing /proc/self/status costs far more, every rank, every frame
    // (docs/PERFORMANCE.md#why-the-code-is-as-it-is).
    rusage usage{};
    if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
    return double(usage.ru_maxrss) * 1024.0;
}

}  // namespace kdswap
