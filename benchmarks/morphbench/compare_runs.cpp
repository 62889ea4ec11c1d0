#include "compare_runs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <sparsemorph/error.h>

namespace morphbench {
namespace {

constexpr double kFreeMs = 0.05;  // below this a frame's morph is free on any device (RESULTS.md)

std::string samplesKey(const CompareOptions& o) {
  if (o.figure == "wall") return "wall_cost_samples_ms";
  if (o.figure == "gpu") return "cost_samples_ms";
  throw sparsemorph::RequestError("--figure takes wall or gpu, not '" + o.figure + "'");
}

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string verdictOf(const MethodChange& c, double alpha) {
  if (c.baseMs < kFreeMs && c.nextMs < kFreeMs) return "free";
  const bool intervalClear = !c.change || c.change->low > 0.0 || c.change->high < 0.0;
  if (c.test.p >= alpha || !intervalClear) return "no change";
  return c.nextMs > c.baseMs ? "slower" : "faster";
}

}  // namespace

nlohmann::json readRun(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sparsemorph::Error(path + ": cannot open the file");
  nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
  if (run.is_discarded() || !run.is_object() || run.value("tool", "") != "morphbench" || !run.contains("records") ||
      !run["records"].is_array()) {
    throw sparsemorph::Error(path + ": not a morphbench --json file");
  }
  for (const auto& r : run["records"]) {
    if (r.is_object() && r.value("skipped", "").empty() && r.value("method", "") != "none" &&
        !r.contains("wall_cost_samples_ms")) {
      throw sparsemorph::Error(path + ": keeps no per-round samples (written by an older morphbench): run it again");
    }
  }
  return run;
}

RunComparison compareRuns(const nlohmann::json& base, const std::string& baseName, const nlohmann::json& next,
                          const std::string& nextName, const CompareOptions& options) {
  const std::string key = samplesKey(options);
  RunComparison out{baseName, nextName, base.value("device", ""), next.value("device", ""), {}, {}, false};
  if (out.baseDevice != out.nextDevice && !options.allowDifferentDevices) {
    throw sparsemorph::RequestError(baseName + " ran on '" + out.baseDevice + "', " + nextName + " on '" +
                                    out.nextDevice + "': --allow-different-devices compares them anyway");
  }
  // Measured records by workload and method (the floor, none, is what costs are measured from).
  using Key = std::pair<std::string, std::string>;
  const auto measured = [&](const nlohmann::json& run) {
    std::map<Key, std::vector<double>> records;
    for (const auto& r : run["records"]) {
      if (r.value("method", "") == "none" || !r.value("skipped", "").empty() || !r.contains(key)) continue;
      records[{r.value("workload", ""), r.value("method", "")}] = r[key].get<std::vector<double>>();
    }
    return records;
  };
  const auto before = measured(base), after = measured(next);
  for (const auto& [k, samples] : before) {
    const auto other = after.find(k);
    if (other == after.end() || samples.empty() || other->second.empty()) {
      out.unmatched.push_back(k.first + " / " + k.second);
      continue;
    }
    MethodChange c{k.first, k.second, samples.size(), other->second.size(), medianOf(samples), medianOf(other->second),
                   std::nullopt, mannWhitneyU(other->second, samples), "", false};
    if (c.baseMs > 0.0 && c.nextMs > 0.0) c.change = medianChange(samples, other->second, options.confidence);
    c.verdict = verdictOf(c, options.alpha);
    // A base cost at or below 0 (the floor's noise on a tiny workload) has no per cent: a
    // significant slow-down from it is past any gate.
    c.failsGate = options.failOnSlowerPercent && c.verdict == "slower" &&
                  (!c.change || c.change->percent > *options.failOnSlowerPercent);
    out.failsGate = out.failsGate || c.failsGate;
    out.rows.push_back(std::move(c));
  }
  for (const auto& [k, samples] : after) {
    if (!before.count(k)) out.unmatched.push_back(k.first + " / " + k.second);
  }
  return out;
}

void printComparison(std::ostream& out, const RunComparison& c, const CompareOptions& o) {
  out << "morphbench --compare " << c.baseName << " (base) " << c.nextName << " (new): the " << o.figure
      << " cost per frame (frame - the floor's, each round), median change with its " << int(o.confidence * 100 + 0.5)
      << "% bootstrap interval, Mann-Whitney U two-sided p, alpha " << o.alpha << "\n";
  if (c.baseDevice != c.nextDevice) out << "  devices differ: '" << c.baseDevice << "' and '" << c.nextDevice << "'\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-22s %-16s %9s %9s %24s %8s  %s\n", "workload", "method", "base ms", "new ms",
                "change [interval]", "p", "verdict");
  out << line;
  for (const MethodChange& m : c.rows) {
    std::string change = "n/a";
    if (m.change) {
      char text[64];
      std::snprintf(text, sizeof text, "%+.1f%% [%+.1f, %+.1f]", m.change->percent, m.change->low, m.change->high);
      change = text;
    }
    std::snprintf(line, sizeof line, "  %-22s %-16s %9.3f %9.3f %24s %8.2g  %s%s\n", m.workload.c_str(),
                  m.method.c_str(), m.baseMs, m.nextMs, change.c_str(), m.test.p, m.verdict.c_str(),
                  m.failsGate ? "  (past --fail-on-slower)" : "");
    out << line;
  }
  for (const std::string& u : c.unmatched) out << "  in one run only: " << u << "\n";
}

std::string comparisonJson(const RunComparison& c, const CompareOptions& o) {
  nlohmann::json root;
  root["tool"] = "morphbench --compare";
  root["base"] = c.baseName;
  root["new"] = c.nextName;
  root["base_device"] = c.baseDevice;
  root["new_device"] = c.nextDevice;
  root["figure"] = o.figure;
  root["alpha"] = o.alpha;
  root["confidence"] = o.confidence;
  root["test"] = "Mann-Whitney U, two-sided, normal approximation with tie and continuity corrections";
  root["rows"] = nlohmann::json::array();
  for (const MethodChange& m : c.rows) {
    nlohmann::json r;
    r["workload"] = m.workload;
    r["method"] = m.method;
    r["base_rounds"] = m.baseRounds;
    r["new_rounds"] = m.nextRounds;
    r["base_median_ms"] = m.baseMs;
    r["new_median_ms"] = m.nextMs;
    r["change_percent"] = m.change ? nlohmann::json(m.change->percent) : nlohmann::json(nullptr);
    r["change_low_percent"] = m.change ? nlohmann::json(m.change->low) : nlohmann::json(nullptr);
    r["change_high_percent"] = m.change ? nlohmann::json(m.change->high) : nlohmann::json(nullptr);
    r["u"] = m.test.u;
    r["p"] = m.test.p;
    r["verdict"] = m.verdict;
    r["fails_gate"] = m.failsGate;
    root["rows"].push_back(std::move(r));
  }
  root["unmatched"] = c.unmatched;
  root["fails_gate"] = c.failsGate;
  return root.dump(2) + "\n";
}

}  // namespace morphbench
