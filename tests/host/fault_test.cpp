// Faults across ranks, injected (KDSWAP_FAULT, src/fault_injection.h) at each phase of the first
// frame on each rank role — the host (rank 0) and render ranks — of a run with host + 2 render
// ranks (3 for the composite, so that a stalled rank has partners waiting for it):
//   - a rank that fails (throws, as a failing read or write would): every rank exits 1, with one
//     error line naming the cause;
//   - a rank that stalls or crashes: the host's frame watchdog (--frame-timeout 4) names the rank
//     and the phase, and every rank ends, the job with a non-zero code.
// Each within 30 s, with no output file (the fault is in frame 0) and no rank left behind.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

struct Fault {
    const char* spec;    // KDSWAP_FAULT
    int np;              // processes
    const char* needle;  // what the one error line must say
    bool allExitOne;     // every rank reports exit 1 (a failure), or the job is ended (watchdog)
    std::string volume = "marschner-lobb:32";
};

void expectCleanEnd(const Fault& f) {
    SCOPED_TRACE(f.spec);
    const std::string dir = freshDir("fault");
    setenv("KDSWAP_FAULT", f.spec, 1);
    const RunResult r = runKdswap(f.np,
                                  "render --volume " + f.volume +
                                      " --brick-res native --size 64x64 --frames 2 "
                                      "--quiet --frame-timeout 4 --out " +
                                      dir + "/f.png",
                                  60);
    unsetenv("KDSWAP_FAULT");
    SCOPED_TRACE(r.output);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.status, 124) << "timed out: a rank was left waiting";
    EXPECT_LT(r.seconds, 30.0);
    EXPECT_EQ(occurrences(r.output, "error:"), 1u);
    EXPECT_NE(r.output.find(f.needle), std::string::npos) << f.needle;
    if (f.allExitOne) {
        for (int code : r.rankCodes) EXPECT_EQ(code, 1);
    }
    EXPECT_TRUE(listDir(dir).empty()) << "no output file";
    EXPECT_NE(
        std::system(
            ("pgrep -f '[k]dswap render --volume .*--out " + dir + "/f.png' > /dev/null").c_str()),
        0)
        << "a rank was left running";
}

TEST(BadInputFaults, AFailingRankEndsEveryRankWithOneLine) {
    for (const Fault& f : {
             Fault{"1:broadcast:0:fail", 3, "rank 1 failed at broadcast of frame 0", true},
             Fault{"2:render:0:fail", 3, "rank 2 failed at render of frame 0", true},
             Fault{"1:composite:0:fail", 3, "rank 1 failed at composite of frame 0", true},
             Fault{"2:gather:0:fail", 3, "rank 2 failed at gather of frame 0", true},
             Fault{"0:broadcast:0:fail", 3, "rank 0 failed at broadcast of frame 0", true},
             Fault{"0:gather:0:fail", 3, "rank 0 failed at gather of frame 0", true},
             Fault{"0:write:0:fail", 3, "rank 0 failed at write of frame 0", true},
             Fault{"0:render:0:fail", 1, "rank 0 failed at render of frame 0", true},
         })
        expectCleanEnd(f);
}

// A render rank that fails as the bricks load, before the reads the render ranks make together
// (a compressed file is decoded once a node, node/brick_read.h): the others must not wait for
// it there. Its message is the one line.
TEST(BadInputFaults, ARankFailingAtTheLoadEndsEveryRank) {
    const std::string dir = freshDir("fault_load");
    VolumeInfo info;
    info.dims = {24, 20, 16};
    info.type = ScalarType::U8;
    VolumeRegion ramp;
    ramp.box = info.indexBox();
    ramp.values.resize(static_cast<std::size_t>(ramp.box.voxelCount()));
    for (std::size_t i = 0; i < ramp.values.size(); ++i) ramp.values[i] = float(i % 200);
    writeNifti(dir + "/ramp.nii.gz", info, ramp);
    for (const char* spec : {"2:load:0:fail", "1:load:0:fail", "3:load:0:fail"}) {
        const std::string needle = std::string("rank ") + spec[0] + " failed at its brick load";
        Fault compressed{spec, 4, needle.c_str(), true};
        compressed.volume = dir + "/ramp.nii.gz";
        expectCleanEnd(compressed);
        expectCleanEnd(Fault{spec, 4, needle.c_str(), true});  // the generator: no joint reads
    }
}

TEST(BadInputFaults, TheWatchdogNamesAStalledOrCrashedRankAndEndsEveryRank) {
    for (const Fault& f : {
             Fault{"1:broadcast:0:stall", 3,
                   "frame 0: render rank 1 did not take the frame's parameters within 4 s", false},
             Fault{"2:render:0:stall", 3, "frame 0: render rank 2 did not finish rendering", false},
             Fault{"2:composite:0:stall", 4, "frame 0: render rank 2 did not finish compositing",
                   false},
             Fault{"1:gather:0:stall", 3, "frame 0: render rank 1 did not come to the gather",
                   false},
             Fault{"1:render:0:exit", 3, "frame 0: render rank 1 did not finish rendering", false},
         })
        expectCleanEnd(f);
}

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer run checks leaks in the kdswap processes of the host tests (scripts/test.sh
// --sanitize): a render rank that leaks 4 KiB must fail with LeakSanitizer's report naming the
// allocation's place, while the others, and the frames, are unharmed. This is what the
// suppressions of Open MPI's leaks (tests/sanitizers/lsan.supp) must not hide.
TEST(BadInputFaults, ALeakInARenderRankIsReportedByTheSanitizerRun) {
    const char* options = std::getenv("ASAN_OPTIONS");
    if (options && std::string(options).find("detect_leaks=0") != std::string::npos)
        GTEST_SKIP() << "leak checks are off (ASAN_OPTIONS=" << options << ")";
    const std::string dir = freshDir("fault_leak");
    setenv("KDSWAP_FAULT", "1:render:0:leak", 1);
    const RunResult r =
        runKdswap(3, "render --volume marschner-lobb:32 --size 64x64 --frames 2 --quiet --out " +
                         dir + "/f.png");
    unsetenv("KDSWAP_FAULT");
    SCOPED_TRACE(r.output);
    EXPECT_EQ(r.rankCodes, (std::vector<int>{0, 23, 0})) << "LeakSanitizer exits 23";
    EXPECT_EQ(occurrences(r.output, "ERROR: LeakSanitizer: detected memory leaks"), 1u);
    EXPECT_NE(r.output.find("Direct leak of 4096 byte(s) in 1 object(s)"), std::string::npos);
    EXPECT_NE(r.output.find("src/fault_injection.cpp"), std::string::npos);
    EXPECT_EQ(listDir(dir).size(), 2u) << "both frames written";
}
#endif

}  // namespace
}  // namespace kdswap::test
