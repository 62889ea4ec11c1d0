#include "report.h"

#include <cmath>
#include <fstream>
#include <thread>
#include <cstdio>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "build_info.h"

namespace morphbench {

namespace sm = sparsemorph;


namespace {

std::string format(const char* fmt, double a) {
  char text[64];
  std::snprintf(text, sizeof text, fmt, a);
  return text;
}

std::string mib(std::uint64_t bytes) { return format("%.2f", static_cast<double>(bytes) / (1024.0 * 1024.0)); }

const MethodResult* find(const WorkloadResult& r, const std::string& method) {
  for (const MethodResult& m : r.methods) {
    if (m.method == method && m.skipped.empty()) return &m;
  }
  return nullptr;
}

// A morph cost this close to zero is noise; ratios against it mean nothing.
constexpr double kNoiseMs = 0.005;

// `cost` picks the figure: the timestamps' (morphCostMs) or the wall clock's (wallCostMs).
std::optional<double> speedupVsDenseAttribute(const WorkloadResult& r, const MethodResult& m,
                                              double MethodResult::*cost = &MethodResult::morphCostMs) {
  const MethodResult* dense = find(r, kBaselineMethod);
  if (!dense || m.method == kFloorMethod || dense->*cost <= kNoiseMs || m.*cost <= kNoiseMs) {
    return std::nullopt;
  }
  return dense->*cost / m.*cost;
}

double perSecond(std::uint64_t deltas, double ms) {
  return ms > kNoiseMs ? static_cast<double>(deltas) / (ms * 1e-3) : 0.0;
}

}  // namespace

void printTable(std::ostream& out, const WorkloadResult& r) {
  out << "\n== " << r.name << ": " << r.description << "\n";
  out << "   " << r.vertices << " vertices, " << r.targets << " targets (" << format("%.1f", r.density * 100.0)
      << "% mean density), " << r.activeTargets << " active, " << r.activeDeltas << " active deltas\n";
  char line[512];
  std::snprintf(line, sizeof line, "   %-16s %9s %9s %9s %9s %17s %9s %9s %9s %9s %10s %10s %11s\n", "method",
                "morph ms", "batched", "draw ms", "frame ms", "(min - max)", "cost ms", "vs d-attr", "wall ms",
                "wall vs", "Mdeltas/s", "device MiB", "max error");
  out << line;
  for (const MethodResult& m : r.methods) {
    if (!m.skipped.empty()) {
      out << "   " << m.method.c_str() << ": skipped, " << m.skipped << "\n";
      continue;
    }
    const auto speedup = speedupVsDenseAttribute(r, m);
    const auto wallSpeedup = speedupVsDenseAttribute(r, m, &MethodResult::wallCostMs);
    const double rate = perSecond(r.activeDeltas, m.morphCostMs) / 1e6;
    const bool floor = m.method == kFloorMethod;
    std::snprintf(line, sizeof line,
                  "   %-16s %9.3f %9s %9.3f %9.3f %8.3f - %6.3f %9s %9s %9s %9s %10s %10s %11.3g%s\n",
                  m.method.c_str(), m.morph.median,
                  m.morphBatchedMs > 0.0 ? format("%.3f", m.morphBatchedMs).c_str() : "-", m.draw.median,
                  m.frame.median, m.frame.min, m.frame.max, floor ? "-" : format("%.3f", m.morphCostMs).c_str(),
                  speedup ? format("%.2fx", *speedup).c_str() : "-", floor ? "-" : format("%.3f", m.wallCostMs).c_str(),
                  wallSpeedup ? format("%.2fx", *wallSpeedup).c_str() : "-",
                  m.method == kFloorMethod || rate == 0.0 ? "-" : format("%.1f", rate).c_str(),
                  mib(m.deviceBytes).c_str(), m.maxPositionError,
                  m.method == kFloorMethod || m.withinBound ? ""
                  : m.droppedTargets > 0                         ? "  (a subset)"
                                                                 : "  (outside the bound)");
    out << line;
    if (!m.note.empty()) out << "      " << m.method.c_str() << ": " << m.note << "\n";
    if (!floor && !m.costsAgree) {
      out << "      " << m.method.c_str() << ": timestamps and wall clock disagree by more than 20% (cost "
          << format("%.3f", m.morphCostMs) << " ms, wall " << format("%.3f", m.wallCostMs) << " ms): trust the wall\n";
    }
  }
  std::string first, worst;
  for (const MethodResult& m : r.methods) {
    if (!m.skipped.empty()) continue;
    first += (first.empty() ? "" : ", ") + m.method + " " + format("%.2f", m.firstFrameWallMs);
    worst += (worst.empty() ? "" : ", ") + m.method + " " + format("%.2f", m.wall.max);
  }
  out << "   first frame, wall ms (what it makes first included): " << first << "\n"
      << "   worst frame after warm-up, wall ms (median above): " << worst << "\n";
  out << "   morph: GPU timestamps (host time for cpu); batched: the morph passes alone, back to back; cost: median\n"
         "   of (frame - none's frame) per round; vs d-attr: dense-attribute's cost / this cost; wall: the same by\n"
         "   wall clock, submit to fence (the figure to trust where the two disagree); Mdeltas/s: active deltas / cost\n";
  const MethodResult* sparse = find(r, kSparseMethod);
  if (sparse && r.reference.copyShaderMs > 0.0) {
    const double bytes = static_cast<double>(r.reference.bytes);
    out << "   reference, the sparse accumulate's " << mib(r.reference.bytes)
        << " MiB (48 B per active delta): copy shader " << format("%.3f", r.reference.copyShaderMs) << " ms ("
        << format("%.2f", bytes / (r.reference.copyShaderMs * 1e6)) << " GB/s), memcpy "
        << format("%.3f", r.reference.memcpyMs) << " ms ("
        << format("%.2f", r.reference.memcpyMs > 0 ? bytes / (r.reference.memcpyMs * 1e6) : 0.0) << " GB/s)\n";
    out << "   sparse morph pass (batched): " << format("%.1f", perSecond(r.activeDeltas, sparse->morphBatchedMs) / 1e6)
        << " M active deltas/s, " << format("%.0f", 100.0 * r.reference.copyShaderMs / sparse->morphBatchedMs)
        << "% of the copy shader's speed, " << format("%.1f", 100.0 * r.reference.memcpyMs / sparse->morphBatchedMs)
        << "% of memcpy's\n";
  }
  if (!r.autoMethod.empty()) {
    out << "   auto picks " << r.autoReason << "\n";
    if (r.autoVsBest > 0.0) {
      out << "   auto's measured cost: " << format("%.2f", r.autoVsBest) << "x the best (" << r.bestMethod << ")\n";
    }
  }
}

void printSweepSummary(std::ostream& out, const std::vector<WorkloadResult>& results, const std::string& key) {
  if (results.size() < 2) return;
  out << "\n== sweep over " << key << "\n";
  if (key == "density") {
    // The crossover: where sparse's cost reaches dense-attribute's (linear between sweep points).
    std::optional<double> previousDiff, previousDensity;
    bool found = false;
    for (const WorkloadResult& r : results) {
      const MethodResult* s = find(r, kSparseMethod);
      const MethodResult* d = find(r, kBaselineMethod);
      if (!s || !d) continue;
      const double diff = s->morphCostMs - d->morphCostMs;
      out << "   density " << format("%.3f", r.density) << ": sparse " << format("%.3f", s->morphCostMs)
          << " ms, dense-attribute " << format("%.3f", d->morphCostMs) << " ms (" << d->boundTargets << " bound)\n";
      if (!found && diff >= 0.0) {
        found = true;
        if (previousDiff) {
          const double t = -*previousDiff / (diff - *previousDiff);
          out << "   crossover: sparse stops beating dense-attribute at about "
              << format("%.1f", 100.0 * (*previousDensity + t * (r.density - *previousDensity))) << "% density\n";
        } else {
          out << "   crossover: at or below " << format("%.1f", 100.0 * r.density) << "% density\n";
        }
      }
      previousDiff = diff;
      previousDensity = r.density;
    }
    if (!found) out << "   crossover: not reached; sparse beats dense-attribute at every density swept\n";
  }
  if (key == "active") {
    // Least squares y = a + b * deltas over the points with active targets, for the cost (frame
    // - none's frame) and for the batched morph pass.
    struct Fit {
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      void add(double x, double y) {
        n += 1;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
      }
      bool valid() const { return n >= 2 && n * sxx - sx * sx > 0; }
      double slope() const { return (n * sxy - sx * sy) / (n * sxx - sx * sx); }
      double intercept() const { return (sy - slope() * sx) / n; }
    } cost, pass;
    const MethodResult* eight = nullptr;
    for (const WorkloadResult& r : results) {
      const MethodResult* s = find(r, kSparseMethod);
      if (!s) continue;
      out << "   active " << r.activeTargets << " (" << r.activeDeltas << " deltas): sparse cost "
          << format("%.3f", s->morphCostMs) << " ms, morph pass batched " << format("%.3f", s->morphBatchedMs)
          << " ms, frame " << format("%.3f", s->frame.median) << " ms\n";
      if (r.activeTargets == 0) {
        out << "   all weights zero: sparse cost is " << format("%.2f", 100.0 * s->morphCostMs / s->frame.median)
            << "% of the frame (morph pass batched " << format("%.3f", s->morphBatchedMs) << " ms)\n";
        continue;
      }
      if (r.activeTargets == 8) eight = s;
      cost.add(static_cast<double>(r.activeDeltas), s->morphCostMs);
      pass.add(static_cast<double>(r.activeDeltas), s->morphBatchedMs);
    }
    for (const auto& [fit, what, eightValue] :
         {std::tuple{&cost, "sparse cost", eight ? eight->morphCostMs : 0.0},
          std::tuple{&pass, "sparse morph pass (batched)", eight ? eight->morphBatchedMs : 0.0}}) {
      if (!fit->valid()) continue;
      out << "   fit: " << what << " = " << format("%.4f", fit->intercept()) << " ms + "
          << format("%.2f", fit->slope() * 1e6) << " ns x active deltas";
      if (eightValue > 0.0) {
        out << "; fixed part = " << format("%.1f", 100.0 * fit->intercept() / eightValue) << "% of the 8-active figure";
      }
      out << "\n";
    }
  }
}

namespace {

nlohmann::json statsJson(const std::string& prefix, const Stats& s, nlohmann::json& record) {
  record[prefix + "_median"] = s.median;
  record[prefix + "_min"] = s.min;
  record[prefix + "_max"] = s.max;
  return record;
}

// lscpu's "Model name": /proc/cpuinfo's "model name" (x86; "unknown" where it has none).
std::string cpuModelName() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
  }
  return "unknown";
}

std::vector<nlohmann::json> records(const RunInfo& info, const std::vector<WorkloadResult>& results) {
  std::vector<nlohmann::json> out;
  for (const WorkloadResult& r : results) {
    for (const MethodResult& m : r.methods) {
      nlohmann::json j;
      j["method"] = m.method.c_str();
      j["workload"] = r.name;
      j["description"] = r.description;
      j["vertices"] = r.vertices;
      j["targets"] = r.targets;
      j["active"] = r.activeTargets;
      j["deltas"] = r.activeDeltas;
      j["density"] = r.density;
      j["skinned"] = r.skinned;
      j["skipped"] = m.skipped;
      j["auto_method"] = r.autoMethod;
      j["auto_vs_best"] = r.autoVsBest;
      j["best_method"] = r.bestMethod;
      statsJson("morph_ms", m.morph, j);
      statsJson("draw_ms", m.draw, j);
      statsJson("frame_ms", m.frame, j);
      statsJson("wall_ms", m.wall, j);
      j["first_frame_wall_ms"] = m.firstFrameWallMs;
      j["morph_on_host"] = m.morphOnHost;
      j["morph_cost_ms"] = m.morphCostMs;
      const auto speedup = speedupVsDenseAttribute(r, m);
      j["speedup_vs_dense_attribute"] = speedup ? nlohmann::json(*speedup) : nlohmann::json(nullptr);
      j["wall_cost_ms"] = m.wallCostMs;
      const auto wallSpeedup = speedupVsDenseAttribute(r, m, &MethodResult::wallCostMs);
      j["wall_speedup_vs_dense_attribute"] = wallSpeedup ? nlohmann::json(*wallSpeedup) : nlohmann::json(nullptr);
      j["costs_agree"] = m.costsAgree;
      j["cost_samples_ms"] = m.costSamples;
      j["wall_cost_samples_ms"] = m.wallCostSamples;
      j["bytes"] = m.deviceBytes;
      j["host_bytes"] = m.hostBytes;
      j["bytes_per_frame"] = m.bytesPerFrame;
      j["bytes_per_second"] =
          m.morphCostMs > kNoiseMs ? static_cast<double>(m.bytesPerFrame) / (m.morphCostMs * 1e-3) : 0.0;
      j["deltas_per_second"] = m.method == kFloorMethod ? 0.0 : perSecond(r.activeDeltas, m.morphCostMs);
      j["morph_batched_ms"] = m.morphBatchedMs;
      j["pass_deltas_per_second"] = m.method == kFloorMethod ? 0.0 : perSecond(r.activeDeltas, m.morphBatchedMs);
      j["bound_targets"] = m.boundTargets;
      j["dense_targets"] = m.encodings.denseTargets;
      j["sparse_targets"] = m.encodings.sparseTargets;
      j["dense_row_bytes"] = m.encodings.denseBytes;
      j["sparse_record_bytes"] = m.encodings.sparseBytes;
      j["stored_deltas"] = m.storedDeltas;
      j["bytes_per_stored_delta"] =
          m.storedDeltas > 0 ? double(m.encodings.denseBytes + m.encodings.sparseBytes) / double(m.storedDeltas) : 0.0;
      j["dropped_targets"] = m.droppedTargets;
      j["max_position_error"] = m.maxPositionError;
      j["max_normal_error"] = m.maxNormalError;
      j["position_bound"] = m.positionBound;
      j["within_bound"] = m.withinBound;
      j["note"] = m.note;
      j["reference_bytes"] = r.reference.bytes;
      j["copy_shader_ms"] = r.reference.copyShaderMs;
      j["memcpy_ms"] = r.reference.memcpyMs;
      j["device"] = info.device;
      j["driver"] = info.driver;
      j["frames"] = info.options.frames;
      j["warmup"] = info.options.warmup;
      j["width"] = info.options.render.width;
      j["height"] = info.options.render.height;
      out.push_back(std::move(j));
    }
  }
  return out;
}

}  // namespace

std::string toJson(const RunInfo& info, const std::vector<WorkloadResult>& results) {
  nlohmann::json root;
  root["tool"] = "morphbench";
  root["device"] = info.device;
  root["driver"] = info.driver;
  root["command"] = info.command;
  root["machine"] = {{"cpu", cpuModelName()}, {"cores", std::thread::hardware_concurrency()}};
  root["build"] = {{"commit", MORPHBENCH_COMMIT}, {"build", MORPHBENCH_BUILD}};
  root["records"] = records(info, results);
  return root.dump(2) + "\n";
}

std::string toCsv(const RunInfo& info, const std::vector<WorkloadResult>& results) {
  const auto rows = records(info, results);
  std::ostringstream out;
  if (rows.empty()) return "";
  std::vector<std::string> keys;
  for (const auto& [key, value] : rows.front().items()) {
    if (!value.is_array()) keys.push_back(key);  // the per-round samples are the JSON's alone
  }
  for (std::size_t i = 0; i < keys.size(); ++i) out << (i ? "," : "") << keys[i];
  out << "\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const auto& v = row.at(keys[i]);
      std::string cell = v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump();
      if (cell.find_first_of(",\"\n") != std::string::npos) {
        std::string quoted = "\"";
        for (char c : cell) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        cell = quoted + "\"";
      }
      out << (i ? "," : "") << cell;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace morphbench
