#pragma once
// Median, minimum and maximum of repeated measurements (morphbench reports medians).
#include <algorithm>
#include <vector>

namespace morphbench {

struct Stats {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};

inline Stats statsOf(std::vector<double> samples) {
  Stats s;
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  const std::size_t n = samples.size();
  s.median = n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
  s.min = samples.front();
  s.max = samples.back();
  return s;
}

}  // namespace morphbench
