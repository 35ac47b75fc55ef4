// The per-frame process figures: the peak resident memory follows an allocation that is
// touched (the previous peak plus 64 MiB, written page by page, raise it by at least 60 MiB,
// whatever earlier tests of the binary held and freed), and the CPU clock advances with work.
#include "src/frame_times.h"

#include <gtest/gtest.h>

#include <vector>

namespace kdswap {
namespace {

TEST(FrameTimes, PeakMemoryFollowsATouchedAllocation) {
    const double before = peakResidentBytes();
    ASSERT_GT(before, 1 << 20);  // a process holds more than a MiB
    std::vector<char> block(static_cast<std::size_t>(before) + (64 << 20));
    for (std::size_t i = 0; i < block.size(); i += 4096) block[i] = static_cast<char>(i);
    const volatile char kept = block[block.size() / 2];  // the writes are used
    (void)kept;
    const double after = peakResidentBytes();
    EXPECT_GE(after - before, 60.0 * (1 << 20)) << before << " -> " << after;
}

TEST(FrameTimes, CpuSecondsAdvanceWithWork) {
    const double start = processCpuSeconds();
    volatile double sink = 0.0;
    for (int i = 0; i < 20000000; ++i) sink = sink + 1e-9 * i;
    EXPECT_GT(processCpuSeconds(), start);
}

}  // namespace
}  // namespace kdswap
