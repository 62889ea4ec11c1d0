#pragma once
// Median, minimum and maximum of repeated measurements (morphbench reports medians).
#include <vector>

#include <sparsemorph/statistics.h>

namespace morphbench {

using Stats = sparsemorph::SampleStats;

inline Stats statsOf(const std::vector<double>& samples) { return sparsemorph::sampleStats(samples); }

}  // namespace morphbench
