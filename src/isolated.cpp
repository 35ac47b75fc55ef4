#include "src/isolated.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "src/clock.h"
#include "src/log.h"

namespace kdswap {
namespace {

// The child's exit codes: anything else (a sanitizer's 1 or 23, abort's signal) is a crash.
constexpr int kPassed = 0, kRefused = 97;

[[noreturn]] void runChild(const std::function<void()>& step) {
    for (const int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) signal(s, SIG_DFL);
    const rlimit noCore{0, 0};
    setrlimit(RLIMIT_CORE, &noCore);
    int code = kPassed;
    try {
        step();
    } catch (...) {
        code = kRefused;
    }
    _exit(code);
}

std::string describe(int status) {
    if (WIFSIGNALED(status)) {
        const int s = WTERMSIG(status);
        return fmt("signal ", s, ", ", strsignal(s));
    }
    return fmt("exit ", WEXITSTATUS(status));
}

}  // namespace

IsolatedOutcome runIsolated(const std::function<void()>& step, double seconds) {
    IsolatedOutcome out;
    const pid_t child = fork();
    if (child < 0) return out;
    if (child == 0) runChild(step);
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    auto pause = std::chrono::microseconds(100);
    int status = 0;
    for (;;) {
        const pid_t done = waitpid(child, &status, WNOHANG);
        if (done == child) break;
        if (done < 0 && errno != EINTR) return out;  // reaped elsewhere: nothing known
        if (Clock::now() >= deadline) {
            kill(child, SIGKILL);
            while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
            }
            out.kind = IsolatedOutcome::Kind::TimedOut;
            out.how = fmt("still running after ", seconds, " s");
            return out;
        }
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, std::chrono::microseconds(20000));
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == kPassed) {
        out.kind = IsolatedOutcome::Kind::Passed;
    } else if (WIFEXITED(status) && WEXITSTATUS(status) == kRefused) {
        out.kind = IsolatedOutcome::Kind::Refused;
    } else {
        out.kind = IsolatedOutcome::Kind::Crashed;
        out.how = describe(status);
    }
    return out;
}

}  // namespace kdswap
