#pragma once
// morphbench --html: one self-contained page of a run (inline SVG charts drawn here, no script,
// font or style from outside): the device and machine, then per workload each method's cost per
// frame (median bar, 10th-90th percentile whisker over its rounds, the ratio against
// dense-attribute written on it, dense-attribute marked as the baseline); with --compare, the base
// run's bars beside the new run's.
#include <string>

#include <nlohmann/json.hpp>

namespace morphbench {

// `run` and `base` (nullable) are morphbench --json documents; `figure` "wall" or "gpu".
std::string benchmarkPage(const nlohmann::json& run, const nlohmann::json* base, const std::string& figure);

}  // namespace morphbench
