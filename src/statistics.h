// Order statistics of timings, the one definition every report uses (frame stats, benchmarks).
#pragma once

#include <vector>

namespace kdswap {

// The median (the mean of the two middle values for an even count); 0 for none.
double median(std::vector<double> values);
// The `q` quantile (0 ≤ q ≤ 1) by the nearest rank: the smallest value with at least q of the
// values at or below it; 0 for none.
double percentile(std::vector<double> values, double q);

}  // namespace kdswap
