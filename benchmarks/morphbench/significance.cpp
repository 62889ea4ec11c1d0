#include "significance.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace morphbench {
namespace {

double median(std::vector<double> v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double upper = v[n / 2];
  if (n % 2) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + n / 2));
}

}  // namespace

RankTest mannWhitneyU(std::span<const double> a, std::span<const double> b) {
  RankTest out;
  const double n1 = double(a.size()), n2 = double(b.size()), n = n1 + n2;
  if (a.empty() || b.empty()) return out;
  // Average ranks over the pooled samples (1-based), and the tie term sum(t^3 - t).
  std::vector<std::pair<double, bool>> pooled;  // value, from a
  for (double x : a) pooled.emplace_back(x, true);
  for (double x : b) pooled.emplace_back(x, false);
  std::sort(pooled.begin(), pooled.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  double rankSumA = 0.0, ties = 0.0;
  for (std::size_t i = 0; i < pooled.size();) {
    std::size_t j = i;
    while (j < pooled.size() && pooled[j].first == pooled[i].first) ++j;
    const double t = double(j - i), rank = 0.5 * double(i + 1 + j);  // the mean of ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k) rankSumA += pooled[k].second ? rank : 0.0;
    ties += t * t * t - t;
    i = j;
  }
  out.u = rankSumA - n1 * (n1 + 1.0) / 2.0;
  const double mean = n1 * n2 / 2.0;
  const double variance = n1 * n2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)));
  if (!(variance > 0.0)) return out;
  const double distance = std::max(std::fabs(out.u - mean) - 0.5, 0.0);
  out.z = std::copysign(distance / std::sqrt(variance), out.u - mean);
  out.p = std::min(1.0, std::erfc(std::fabs(out.z) / std::sqrt(2.0)));
  return out;
}

MedianChange medianChange(std::span<const double> base, std::span<const double> next, double confidence,
                          std::uint32_t resamples, std::uint64_t seed) {
  if (base.empty() || next.empty()) throw std::invalid_argument("medianChange: an empty sample");
  const std::vector<double> b(base.begin(), base.end()), x(next.begin(), next.end());
  const double baseMedian = median(b), nextMedian = median(x);
  if (!(baseMedian > 0.0) || !(nextMedian > 0.0)) throw std::invalid_argument("medianChange: a median not above 0");
  MedianChange out;
  out.percent = (nextMedian / baseMedian - 1.0) * 100.0;
  std::mt19937_64 random(seed);
  std::vector<double> changes, rb(b.size()), rx(x.size());
  changes.reserve(resamples);
  for (std::uint32_t r = 0; r < resamples; ++r) {
    for (double& v : rb) v = b[random() % b.size()];
    for (double& v : rx) v = x[random() % x.size()];
    const double mb = median(rb), mx = median(rx);
    if (mb > 0.0) changes.push_back((mx / mb - 1.0) * 100.0);
  }
  if (changes.empty()) return {out.percent, out.percent, out.percent};
  std::sort(changes.begin(), changes.end());
  const double tail = (1.0 - confidence) / 2.0;
  const auto at = [&](double q) {
    return changes[std::min(changes.size() - 1, std::size_t(q * double(changes.size() - 1) + 0.5))];
  };
  out.low = at(tail);
  out.high = at(1.0 - tail);
  return out;
}

}  // namespace morphbench
