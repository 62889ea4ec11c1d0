#include "sparsemorph/statistics.h"

#include <algorithm>
#include <vector>

namespace sparsemorph {

double median(std::span<const double> samples) {
  return sampleStats(samples).median;
}

SampleStats sampleStats(std::span<const double> samples) {
  if (samples.empty()) return {};
  std::vector<double> sorted(samples.begin(), samples.end());
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  return {n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]), sorted.front(), sorted.back()};
}

}  // namespace sparsemorph
