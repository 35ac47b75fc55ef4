// The process CPU clock and peak memory for per-frame timings.
#include "src/frame_times.h"

#include <time.h>

#include <cstdio>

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
    FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0.0;
    char line[256];
    long long kib = 0;
    while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "VmHWM: %lld kB", &kib) == 1) break;
    std::fclose(f);
    return double(kib) * 1024.0;
}

}  // namespace kdswap
