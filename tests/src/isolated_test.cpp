// runIsolated: each way a step can end in its child (returns, throws, a signal, an exit of
// its own, a hang past the time given) is told apart, and no child is left behind.
#include "src/isolated.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

#include "src/log.h"

namespace kdswap {
namespace {

using Kind = IsolatedOutcome::Kind;

// No child of this process is left, running or unreaped.
void expectNoChild() {
    EXPECT_EQ(waitpid(-1, nullptr, WNOHANG), -1);
    EXPECT_EQ(errno, ECHILD);
}

TEST(UnitIsolated, EachEndingIsToldApart) {
    EXPECT_EQ(runIsolated([] {}, 10).kind, Kind::Passed);
    EXPECT_EQ(runIsolated([] { throw Error("refused"); }, 10).kind, Kind::Refused);

    const IsolatedOutcome segv = runIsolated([] { raise(SIGSEGV); }, 10);
    EXPECT_EQ(segv.kind, Kind::Crashed);
    EXPECT_EQ(segv.how, "signal 11, " + std::string(strsignal(SIGSEGV)));

    // A sanitizer's report ends the child with its own code, never the step's.
    const IsolatedOutcome exited = runIsolated([] { _exit(23); }, 10);
    EXPECT_EQ(exited.kind, Kind::Crashed);
    EXPECT_EQ(exited.how, "exit 23");

    const IsolatedOutcome aborted = runIsolated([] { std::abort(); }, 10);
    EXPECT_EQ(aborted.kind, Kind::Crashed);
    EXPECT_EQ(aborted.how, "signal 6, " + std::string(strsignal(SIGABRT)));
    expectNoChild();
}

TEST(UnitIsolated, AStepPastItsTimeIsKilledAndReaped) {
    const auto start = std::chrono::steady_clock::now();
    const IsolatedOutcome hung =
        runIsolated([] { std::this_thread::sleep_for(std::chrono::seconds(60)); }, 0.3);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(hung.kind, Kind::TimedOut);
    EXPECT_EQ(hung.how, "still running after 0.3 s");
    EXPECT_LT(seconds, 10.0);  // not the step's 60 s
    expectNoChild();
}

// What the child does stays in the child: the parent's memory is as it was.
TEST(UnitIsolated, TheStepRunsInACopy) {
    int value = 1;
    EXPECT_EQ(runIsolated([&] { value = 2; }, 10).kind, Kind::Passed);
    EXPECT_EQ(value, 1);
}

}  // namespace
}  // namespace kdswap
