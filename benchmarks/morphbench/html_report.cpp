#include "html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include <sparsemorph/tools/compare_report.h>

namespace morphbench {
namespace {

std::string number(double v, const char* format = "%.3f") {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

struct Bar {
  std::string method;
  bool base = false;  // the compared base run's
  double median = 0.0, low = 0.0, high = 0.0;  // 10th and 90th percentiles of the rounds
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * double(v.size() - 1);
  const std::size_t i = std::size_t(at);
  return i + 1 < v.size() ? v[i] + (at - double(i)) * (v[i + 1] - v[i]) : v.back();
}

// Per workload, in the run's order, each measured method's bar (the floor, none, aside).
std::map<std::string, std::vector<Bar>> barsOf(const nlohmann::json& run, const std::string& key, bool base,
                                               std::vector<std::string>& order) {
  std::map<std::string, std::vector<Bar>> out;
  for (const auto& r : run.at("records")) {
    const std::string method = r.value("method", ""), workload = r.value("workload", "");
    if (method == "none" || !r.value("skipped", "").empty() || !r.contains(key) || r[key].empty()) continue;
    if (std::find(order.begin(), order.end(), workload) == order.end()) order.push_back(workload);
    const std::vector<double> samples = r[key].get<std::vector<double>>();
    out[workload].push_back({method, base, quantile(samples, 0.5), quantile(samples, 0.1), quantile(samples, 0.9)});
  }
  return out;
}

void chart(std::ostream& out, const std::string& workload, std::vector<Bar> bars, const std::string& figure) {
  constexpr double kLabel = 150.0, kWidth = 460.0, kRow = 22.0, kTop = 24.0;
  double baseline = 0.0, scale = 0.0;
  for (const Bar& b : bars) {
    if (b.method == "dense-attribute" && !b.base) baseline = b.median;
    scale = std::max(scale, std::max(b.high, b.median));
  }
  scale = scale > 0.0 ? scale : 1.0;
  std::stable_sort(bars.begin(), bars.end(), [](const Bar& a, const Bar& b) { return a.method < b.method; });
  const double height = kTop + kRow * double(bars.size()) + 24.0;
  out << "<figure class=\"workload\" data-workload=\"" << sparsemorph::escapeMarkup(workload) << "\"><figcaption>" << sparsemorph::escapeMarkup(workload)
      << ": " << figure << " cost per frame, ms (bar: median of the rounds; line: 10th to 90th percentile)</figcaption>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kLabel + kWidth + 170 << "\" height=\"" << height
      << "\" role=\"img\">\n";
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const double y = kTop + kRow * double(i);
    const double w = std::max(1.0, kWidth * std::max(b.median, 0.0) / scale);
    const bool isBaseline = b.method == "dense-attribute";
    const std::string cls = std::string("bar") + (isBaseline ? " baseline" : "") + (b.base ? " base-run" : " new-run");
    out << "<text x=\"" << kLabel - 6 << "\" y=\"" << y + 14 << "\" text-anchor=\"end\">" << sparsemorph::escapeMarkup(b.method)
        << (b.base ? " (base)" : "") << "</text>";
    out << "<rect class=\"" << cls << "\" data-method=\"" << sparsemorph::escapeMarkup(b.method) << "\" x=\"" << kLabel << "\" y=\"" << y + 3
        << "\" width=\"" << number(w, "%.1f") << "\" height=\"" << kRow - 6 << "\"><title>" << sparsemorph::escapeMarkup(b.method)
        << ": median " << number(b.median) << " ms</title></rect>";
    out << "<line x1=\"" << number(kLabel + kWidth * std::max(b.low, 0.0) / scale, "%.1f") << "\" x2=\""
        << number(kLabel + kWidth * std::max(b.high, 0.0) / scale, "%.1f") << "\" y1=\"" << y + 11 << "\" y2=\"" << y + 11
        << "\" class=\"spread\"/>";
    std::string label = number(b.median) + " ms";
    if (isBaseline) {
      label += " baseline";
    } else if (baseline > 0.0 && b.median > 0.0 && !b.base) {
      label += ", " + number(baseline / b.median, "%.2f") + "x";
    }
    const double end = std::max(w, kWidth * std::max(b.high, 0.0) / scale);  // past the bar and its line
    out << "<text class=\"value\" x=\"" << number(kLabel + end + 6, "%.1f") << "\" y=\"" << y + 14 << "\">" << label
        << "</text>\n";
  }
  out << "</svg></figure>\n";
}

constexpr const char* kStyle = R"(
body { font: 14px/1.4 sans-serif; margin: 1.5em; color: #222; }
dl { display: grid; grid-template-columns: max-content auto; gap: 0 1em; } dt { color: #666; } dd { margin: 0; }
figure { margin: 1.2em 0; } figcaption { font-weight: bold; margin-bottom: 0.3em; }
svg text { font: 12px sans-serif; fill: #222; }
rect.bar { fill: #4a78b5; } rect.baseline { fill: #999; } rect.base-run { fill-opacity: 0.45; }
line.spread { stroke: #222; stroke-width: 1.5; }
)";

}  // namespace

std::string benchmarkPage(const nlohmann::json& run, const nlohmann::json* base, const std::string& figure) {
  const std::string key = figure == "gpu" ? "cost_samples_ms" : "wall_cost_samples_ms";
  std::vector<std::string> order;
  auto bars = barsOf(run, key, false, order);
  if (base) {
    std::vector<std::string> baseOrder;
    for (auto& [workload, list] : barsOf(*base, key, true, baseOrder)) {
      if (bars.count(workload)) bars[workload].insert(bars[workload].end(), list.begin(), list.end());
    }
  }
  std::ostringstream out;
  out << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>morphbench on "
      << sparsemorph::escapeMarkup(run.value("device", "")) << "</title><style>" << kStyle << "</style></head>\n<body>\n<h1>morphbench on "
      << sparsemorph::escapeMarkup(run.value("device", "")) << "</h1>\n<dl>";
  const auto item = [&](const char* k, const std::string& v) { out << "<dt>" << k << "</dt><dd>" << sparsemorph::escapeMarkup(v) << "</dd>"; };
  item("driver", run.value("driver", ""));
  if (run.contains("machine")) {
    item("machine", run["machine"].value("cpu", "") + ", " + std::to_string(run["machine"].value("cores", 0)) + " cores");
  }
  if (run.contains("build")) item("build", run["build"].value("commit", "") + " (" + run["build"].value("build", "") + ")");
  item("command", run.value("command", ""));
  if (base) item("compared with", base->value("command", "") + " on " + base->value("device", ""));
  out << "</dl>\n<p>The cost of a method is its frame minus the floor's (none) in the same interleaved round; the "
         "ratio is dense-attribute's median over the method's, measured in this run.</p>\n";
  for (const std::string& workload : order) chart(out, workload, bars[workload], figure);
  out << "</body></html>\n";
  return out.str();
}

}  // namespace morphbench
