// The one median and percentile of the reports, against values worked by hand.
#include "src/statistics.h"

#include <gtest/gtest.h>

namespace kdswap {
namespace {

TEST(Statistics, MedianIsTheMiddleOrTheMeanOfTheTwoMiddleValues) {
    EXPECT_EQ(median({}), 0.0);
    EXPECT_EQ(median({7.0}), 7.0);
    EXPECT_EQ(median({3.0, 1.0, 2.0}), 2.0);
    EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
    EXPECT_EQ(median({10.0, -1.0, 10.0, 10.0, 0.0}), 10.0);
}

TEST(Statistics, PercentileIsTheNearestRank) {
    std::vector<double> v;
    for (int i = 20; i >= 1; --i) v.push_back(i);  // 1 … 20, unsorted
    EXPECT_EQ(percentile(v, 0.95), 19.0);          // ⌈0.95·20⌉ = 19th value
    EXPECT_EQ(percentile(v, 0.5), 10.0);
    EXPECT_EQ(percentile(v, 0.0), 1.0);
    EXPECT_EQ(percentile(v, 1.0), 20.0);
    EXPECT_EQ(percentile({5.0}, 0.95), 5.0);
    EXPECT_EQ(percentile({}, 0.95), 0.0);
}

}  // namespace
}  // namespace kdswap
