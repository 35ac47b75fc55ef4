// The one clock of the project's timings: a monotonic wall clock, and seconds since a point of
// it.
#pragma once

#include <chrono>

namespace kdswap {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace kdswap
