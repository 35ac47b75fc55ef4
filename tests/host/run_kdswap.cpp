// Process helpers for the host tests.
#include "tests/host/run_kdswap.h"

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace kdswap::test {

RunResult runKdswap(int np, const std::string& args, int timeoutSeconds) {
    // Each rank reports its own exit code, so the test can check that every rank failed.
    const std::string wrapped =
        std::string(
            "sh -c '\"$0\" \"$@\"; code=$?; echo \"kdswap-exit ${OMPI_COMM_WORLD_RANK} "
            "$code\"; exit $code' ") +
        KDSWAP_BINARY + " " + args;
    // Open MPI's mpiexec kills the other ranks once one exits non-zero, before they can report
    // their own code; with the abort off it waits for every rank (a blocked one meets the
    // timeout instead).
    // KDSWAP_TEST_MPIEXEC replaces the launcher and its flags: the cluster tests run the same
    // checks across the nodes of scripts/netcluster.sh.
    const char* launcher = std::getenv("KDSWAP_TEST_MPIEXEC");
    const std::string mpiexec = launcher && *launcher
                                    ? std::string(launcher)
                                    : std::string(KDSWAP_MPIEXEC) + " " + KDSWAP_MPIEXEC_FLAGS;
    const std::string command = "OMPI_MCA_orte_abort_on_non_zero_status=0 timeout " +
                                std::to_string(timeoutSeconds) + " " + mpiexec + " -n " +
                                std::to_string(np) + " " + wrapped + " 2>&1";
    RunResult r;
    r.rankCodes.assign(np, -1);
    const auto start = std::chrono::steady_clock::now();
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe)) r.output += buffer;
    const int status = pclose(pipe);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::istringstream lines(r.output);
    std::string line;
    while (std::getline(lines, line)) {
        int rank = -1, code = -1;
        if (std::sscanf(line.c_str(), "kdswap-exit %d %d", &rank, &code) == 2 && rank >= 0 &&
            rank < np)
            r.rankCodes[rank] = code;
    }
    // With the abort off, Open MPI 4's mpiexec returns 0 whatever the ranks returned: the
    // status is then the first failing rank's code, as mpiexec reports by default.
    if (r.status == 0)
        for (const int code : r.rankCodes)
            if (code != 0) {
                r.status = code;
                break;
            }
    return r;
}

std::string freshDir(const std::string& name) {
    std::string dir = std::string(KDSWAP_TEST_TMP) + "/" + name;
    std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
    return dir;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
}

bool fileExists(const std::string& path) {
    struct stat st {};
    return stat(path.c_str(), &st) == 0;
}

std::vector<std::string> listDir(const std::string& dir) {
    std::vector<std::string> names;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d)) {
            const std::string n = e->d_name;
            if (n != "." && n != "..") names.push_back(n);
        }
        closedir(d);
    }
    return names;
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace kdswap::test
