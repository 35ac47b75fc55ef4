// Ctrl-C on a batch (issue 11): SIGINT to mpiexec, which passes SIGTERM to the ranks, ends every
// rank within 5 s at a frame boundary: the host reports one error line naming the signal and the
// frames written, no rank is left, and every frame file is whole (written via a temporary file
// renamed into place: none is left). The run fails (exit 1), as an interrupted batch must.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "src/image.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

TEST(BadInputSignals, SigintEndsABatchAtAFrameBoundary) {
    const std::string dir = freshDir("signal_batch");
    // Launch, wait for the fourth frame, interrupt, and time the end (all in one shell, which
    // knows mpiexec's pid).
    const std::string script =
        fmt("OMPI_MCA_rmaps_base_oversubscribe=1 ", KDSWAP_MPIEXEC, " ", KDSWAP_MPIEXEC_FLAGS,
            " -n 3 ", KDSWAP_BINARY,
            " render --volume marschner-lobb:48 --brick-res native --size 96x96 --frames 100000 "
            "--quiet --out ",
            dir, "/f.png > ", dir, "/log 2>&1 & pid=$!; ", "for i in $(seq 1 600); do [ -e ", dir,
            "/f_0003.png ] && break; sleep 0.1; done; ",
            "start=$(date +%s%N); kill -INT $pid; wait $pid; code=$?; end=$(date +%s%N); ",
            "echo \"code $code ms $(( (end - start) / 1000000 ))\" > ", dir, "/result");
    ASSERT_EQ(std::system(("timeout 120 sh -c '" + script + "'").c_str()), 0);
    std::ifstream result(dir + "/result");
    std::string word;
    int code = -1;
    long ms = -1;
    result >> word >> code >> word >> ms;
    std::ifstream logFile(dir + "/log");
    std::stringstream log;
    log << logFile.rdbuf();
    SCOPED_TRACE(log.str());
    EXPECT_NE(code, 0) << "an interrupted batch fails";
    EXPECT_GE(ms, 0);
    EXPECT_LT(ms, 5000) << "every rank ends within 5 s";
    const std::string text = log.str();
    EXPECT_NE(text.find("error: interrupted by SIG"), std::string::npos);
    std::size_t errors = 0;
    for (std::size_t p = text.find("error:"); p != std::string::npos;
         p = text.find("error:", p + 1))
        ++errors;
    EXPECT_EQ(errors, 1u);
    // No rank left behind, and the frames written are whole.
    // ("[k]dswap": the pattern must not match pgrep's own shell.)
    EXPECT_NE(std::system(("pgrep -f '[k]dswap render --volume marschner-lobb:48 .*--out " + dir +
                           "/f.png' > /dev/null")
                              .c_str()),
              0);
    int frames = 0;
    for (const std::string& name : listDir(dir)) {
        EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
        if (name.rfind("f_", 0) != 0) continue;
        EXPECT_EQ(readImage(dir + "/" + name).width(), 96) << name;
        ++frames;
    }
    EXPECT_GE(frames, 4);
}

}  // namespace
}  // namespace kdswap::test
