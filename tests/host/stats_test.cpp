// What the host keeps of a run's frame stats (host/stats.h): every frame for --stats, or a
// bounded window for the closing summary, so that a session of hours does not grow with its
// frame count (scripts/soak.sh found ~300 bytes a frame before).
#include "host/stats.h"

#include <gtest/gtest.h>

#include <string>

namespace kdswap::host {
namespace {

// 505 frames of 2 s, then 500 of 1 s: over all of them the median total is 2 s, over the last
// 1000 (500 of each) it is 1.5 s.
FrameHistory runOf(bool keepAll) {
    FrameHistory history(keepAll);
    for (int i = 0; i < 1005; ++i) {
        FrameStats s;
        s.frame = i;
        s.totalSeconds = i < 505 ? 2.0 : 1.0;
        history.add(s);
    }
    return history;
}

TEST(UnitFrameHistory, ASessionKeepsTheLastFramesOnly) {
    const FrameHistory history = runOf(false);
    EXPECT_EQ(history.count(), 1005);
    ASSERT_EQ(history.kept().size(), FrameHistory::kSummaryFrames);
    EXPECT_EQ(history.kept().front().frame, 5);
    EXPECT_EQ(history.last().frame, 1004);
    const std::string line = formatRunSummary(history);
    EXPECT_EQ(line.rfind("1005 frames, median total 1.5000 s", 0), 0u) << line;
    EXPECT_NE(line.find("medians over the last 1000 frames"), std::string::npos) << line;
}

TEST(UnitFrameHistory, StatsKeepEveryFrame) {
    const FrameHistory history = runOf(true);
    EXPECT_EQ(history.kept().size(), 1005u);
    const std::string line = formatRunSummary(history);
    EXPECT_EQ(line.rfind("1005 frames, median total 2.0000 s", 0), 0u) << line;
    EXPECT_NE(line.find("(medians over frames of"), std::string::npos) << line;
}

}  // namespace
}  // namespace kdswap::host
