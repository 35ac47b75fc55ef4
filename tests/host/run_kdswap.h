// Runs the kdswap executable under mpiexec for the host tests, capturing its output and the
// exit code of every rank (each rank runs inside `sh -c` that prints "kdswap-exit RANK CODE";
// mpiexec is told not to kill the others when one rank fails, so that every rank reports).
// KDSWAP_TEST_MPIEXEC, when set, is the launcher with its flags (the cluster tests:
// "scripts/netcluster.sh mpirun --nodes K --oversubscribe").
#pragma once

#include <string>
#include <vector>

namespace kdswap::test {

struct RunResult {
    int status = -1;             // mpiexec's exit status (124: timed out), else the first
                                 // non-zero rank code (-1: a rank that never reported)
    std::string output;          // stdout and stderr together
    std::vector<int> rankCodes;  // exit code per rank, in rank order (missing: -1)
    double seconds = 0.0;
};

// `np` processes; `args` are kdswap's arguments (shell-quoted by the caller where needed).
RunResult runKdswap(int np, const std::string& args, int timeoutSeconds = 120);

// A fresh empty folder under the test build's tmp/ for one test.
std::string freshDir(const std::string& name);

bool fileExists(const std::string& path);
// How often `what` occurs in `text` (e.g. "error: " in a run's output: its error lines).
std::size_t occurrences(const std::string& text, const std::string& what);
std::vector<std::string> listDir(const std::string& dir);
void writeText(const std::string& path, const std::string& text);

}  // namespace kdswap::test
