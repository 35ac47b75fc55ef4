// Running one step in a child process, so that a library's crash on bad input (libhdf5 on a
// corrupt file: docs/RELIABILITY.md) becomes an outcome the caller reports in one line, instead
// of a signal that ends the rank and, with it, the job.
#pragma once

#include <functional>
#include <string>

namespace kdswap {

struct IsolatedOutcome {
    enum class Kind {
        Passed,       // the step returned
        Refused,      // the step threw (the caller repeats it in process to get the message)
        Crashed,      // a signal, or an exit the step never makes (a sanitizer's report)
        TimedOut,     // still running after the time given: killed
        Unavailable,  // no child could be made or waited for: nothing is known
    };
    Kind kind = Kind::Unavailable;
    std::string how;  // for Crashed and TimedOut: "signal 11, Segmentation fault", "exit 23"
};

// Forks; the child runs `step` with the default action for the crash signals (so neither
// Open MPI's nor a sanitizer's handler reports it) and no core file, and ends with _exit. The
// parent waits at most `seconds`. The step must not touch MPI or anything shared with the
// parent's other threads: it runs in a copy of the process that holds only the calling thread.
IsolatedOutcome runIsolated(const std::function<void()>& step, double seconds);

}  // namespace kdswap
