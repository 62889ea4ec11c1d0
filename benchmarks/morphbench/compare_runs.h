#pragma once
// morphbench --compare: two runs' JSON (each round's cost kept, --json), per workload and method
// present in both, the change of the median cost with a bootstrap interval and a Mann-Whitney U
// test, and a verdict at a stated alpha (docs/morphbench.md, "Comparing two runs").
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "significance.h"

namespace morphbench {

struct CompareOptions {
  std::string figure = "wall";  // "wall": wall_cost_samples_ms; "gpu": cost_samples_ms (timestamps)
  double alpha = 0.05;
  double confidence = 0.95;
  bool allowDifferentDevices = false;
  std::optional<double> failOnSlowerPercent;  // exit 1 when a significant slow-down passes it
};

struct MethodChange {
  std::string workload, method;
  std::size_t baseRounds = 0, nextRounds = 0;
  double baseMs = 0.0, nextMs = 0.0;  // medians of the figure
  std::optional<MedianChange> change;  // none where a median is not above 0
  RankTest test;
  std::string verdict;  // "faster", "slower", "no change", or "free" (both under 0.05 ms)
  bool failsGate = false;
};

struct RunComparison {
  std::string baseName, nextName, baseDevice, nextDevice;
  std::vector<MethodChange> rows;
  std::vector<std::string> unmatched;  // "workload / method" in one run only
  bool failsGate = false;
};

// A morphbench --json file; sparsemorph::Error naming the file when it cannot be read, is not
// morphbench's JSON, or keeps no samples.
nlohmann::json readRun(const std::string& path);

// Throws sparsemorph::RequestError for runs from different devices (unless allowed) or a figure
// that is not wall or gpu.
RunComparison compareRuns(const nlohmann::json& base, const std::string& baseName, const nlohmann::json& next,
                          const std::string& nextName, const CompareOptions& options);

void printComparison(std::ostream& out, const RunComparison& comparison, const CompareOptions& options);
std::string comparisonJson(const RunComparison& comparison, const CompareOptions& options);

}  // namespace morphbench
