#pragma once
// morphbench's output: the table on stdout, the JSON and CSV files, and the sweep summaries.
#include <ostream>
#include <string>
#include <vector>

#include "measure.h"

namespace morphbench {

struct RunInfo {
  std::string device;
  std::string driver;
  std::string command;
  RunOptions options;
};

void printTable(std::ostream& out, const WorkloadResult& result);
// What the sweeps show: the crossover density, how sparse cost grows with the active deltas.
void printSweepSummary(std::ostream& out, const std::vector<WorkloadResult>& results, const std::string& sweepKey);

std::string toJson(const RunInfo& info, const std::vector<WorkloadResult>& results);
std::string toCsv(const RunInfo& info, const std::vector<WorkloadResult>& results);

}  // namespace morphbench
