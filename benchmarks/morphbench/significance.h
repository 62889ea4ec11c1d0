#pragma once
// Whether two runs' samples of one figure differ: the Mann-Whitney U test (as Google Benchmark's
// tools/compare.py applies it to repetitions) and a bootstrap interval of the change of the median
// (as criterion reports one). Pure functions over samples: morphbench --compare and its tests.
#include <cstdint>
#include <span>

namespace morphbench {

struct RankTest {
  double u = 0.0;  // U of the first sample: the pairs (a, b) with a > b, ties counted half
  double z = 0.0;  // its normal approximation, tie- and continuity-corrected
  double p = 1.0;  // two-sided
};

// Normal approximation with the tie correction and a continuity correction of 0.5 (scipy's
// mannwhitneyu with method="asymptotic"): right for the 20 or more rounds a run keeps. p is 1
// where either sample is empty or every value is equal.
RankTest mannWhitneyU(std::span<const double> a, std::span<const double> b);

struct MedianChange {
  double percent = 0.0;  // (median(next) / median(base) - 1) * 100
  double low = 0.0;      // the bootstrap interval of that figure
  double high = 0.0;
};

// The change of the median from `base` to `next`, with a percentile bootstrap interval at
// `confidence` (each sample resampled with replacement, `resamples` times, from a fixed seed so
// that a comparison reads the same every time). Both medians must be positive.
MedianChange medianChange(std::span<const double> base, std::span<const double> next, double confidence = 0.95,
                          std::uint32_t resamples = 2000, std::uint64_t seed = 1);

}  // namespace morphbench
