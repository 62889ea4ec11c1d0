// morphbench: dense versus sparse morphing, measured. Runs every method (none, sparse,
// dense-compute, dense-attribute, cpu) on each workload with GPU timestamps, checks every method's
// result against the CPU reference and prints a table; --json / --csv keep every figure.
// Exit code: 0 done, 1 a method's result fell outside the stated precision or the validation layer
// reported something, 2 bad arguments or set-up errors.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include <nlohmann/json.hpp>

#include "cli_options.h"
#include "compare_runs.h"
#include "html_report.h"
#include "host_allocator.h"
#include "measure.h"
#include "report.h"
#include "workload.h"

namespace {

namespace sm = sparsemorph;
using namespace morphbench;

struct WorkloadArg {
  std::string name;
  std::optional<ProceduralSpec> procedural;
  std::optional<AssetSpec> asset;
};

struct Args {
  std::vector<WorkloadArg> workloads;
  std::string sweepKey;
  std::vector<std::string> sweepValues;
  RunOptions run;
  bool noAuto = false;  // skip the cost model (and its calibration) behind the auto report
  std::uint32_t instances = 1;  // --instances N: every workload as a crowd of N
  std::string json;
  std::string csv;
  std::string html;  // --html FILE: the run's page (with --compare, beside the base's)
  sm::ContextOptions context;
  bool listDevices = false;
  // --compare BASE.json [NEW.json]: two runs compared (one file: against this run).
  std::vector<std::string> compare;
  CompareOptions compareOptions;
  std::string compareJson;
  bool compareOptionGiven = false;  // a comparison option, which needs --compare
};

void usage(std::FILE* out) {
  std::fputs(
      "usage: morphbench [WORKLOAD]... [--sweep KEY=V1,V2,...] [--methods LIST] [options]\n"
      "Workloads (run in order; none given: the bundled asset, animated):\n"
      "  --asset FILE [--targets DIR | A.obj ...]  a .gltf/.glb, or a base .obj and its targets; pose by\n"
      "        [--active K [--active-weight W]] [--seed S] [--weight NAME=W]... [--weight-index I=W]...\n"
      "        [--time T]"
      " [--animate] [--animation NAME|INDEX] [--unskinned] [--epsilon E|P%] (these apply to the last\n"
      "        --asset; before any workload, to the bundled head)\n"
      "  --procedural vertices=N,targets=T,density=D[-D2],active=K,seed=S,weight=W,joints=J  (any subset; face-50 for\n"
      "        the rest; without weight=, the active targets get random weights in [-0.5, 1.5])\n"
      "  --preset face-14|face-50|arkit|scan|crowd|large|character|all\n"
      "  --sweep active=0,1,2,4,...|density=0.02,0.05,...|vertices=...  copies of the last workload\n"
      "        (active also works on an asset; density and vertices need a procedural one)\n"
      "Methods:  --methods none,sparse,sparse-vertex,dense-compute,dense-attribute,cpu,auto (default: all but auto;\n"
      "          auto is measured as the method it picks for the workload's first frame)\n"
      "          --dense-binding all|active  dense-attribute binds every target (the classic way, default)\n"
      "                                      or only the active ones (three.js)\n"
      "          --dense-layout classic|packed  dense-attribute reads a target as two snorm16 attributes\n"
      "                                      (position, normal; the classic way, default) or as one\n"
      "                                      uvec4 attribute holding both (half the attributes)\n"
      "          --threads N   threads of the cpu method (default: every core)\n"
      "Measurement: --frames N (100) --warmup N (10) --size WxH (512x512)\n"
      "          --instances N  every workload as N copies, each its own morph and pose (a crowd; animated\n"
      "                         copies out of step); the evaluator's shared data is uploaded once\n"
      "          --unbatched    sparse evaluates each part (instance, primitive) alone instead of all\n"
      "                         of them in one batch (one compaction, one accumulate dispatch)\n"
      "Output:   a table on stdout; --json FILE, --csv FILE; --html FILE (a page of charts: cost per method,\n"
      "          dense-attribute the baseline; with --compare, the base beside); --quiet drops the progress\n"
      "Auto:     each workload reports what --method auto picks and how close it came to the best;\n"
      "          --no-auto skips it (and the one-time calibration of the device's cost model)\n"
      "Device:   --device NAME|INDEX (default the fastest present, or SPARSEMORPH_DEVICE) --validation --list-devices\n"
      "Compare:  --compare BASE.json NEW.json  two --json runs: per workload and method in both, the median\n"
      "          cost's change with a 95% bootstrap interval and a Mann-Whitney U test; faster, slower or\n"
      "          no change (runs nothing); --compare BASE.json with workloads: this run against BASE\n"
      "          --figure wall|gpu (wall: the wall-clock cost, default; gpu: the timestamps') --alpha A (0.05)\n"
      "          --allow-different-devices  --fail-on-slower PCT (exit 1 when a method got significantly\n"
      "          slower by more than PCT%)  --compare-json FILE (the comparison as JSON)\n",
      out);
}

using sm::cli::ArgumentList;
using sm::cli::UsageError;

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

bool isPoseOption(const std::string& a) {
  return a == "--weight" || a == "--weight-index" || a == "--time" || a == "--animation" || a == "--epsilon";
}
bool isAssetOption(const std::string& a) {
  return isPoseOption(a) || a == "--targets" || a == "--active" || a == "--seed" || a == "--active-weight" ||
         a == "--animate" || a == "--unskinned";
}

// Options that pose the last --asset: the shared pose options, --targets, --active and friends.
bool parseAssetOption(const std::string& a, ArgumentList& list, AssetSpec* asset) {
  const bool poseOption = isPoseOption(a);
  if (!isAssetOption(a)) return false;
  if (!asset) throw UsageError(a + " applies to an --asset (or, before any workload, to the bundled head); a " +
                               "workload came before it");
  if (poseOption) return sm::cli::parseSharedOption(a, list, {&asset->pose, nullptr, nullptr, &asset->epsilon});
  if (a == "--targets") {
    for (const std::string& t : list.values(a, "a directory or OBJ files")) asset->objTargets.emplace_back(t);
  } else if (a == "--active" || a == "--seed") {
    const std::uint32_t n = sm::cli::parseCount(a, list.value(a, "a count"));
    if (a == "--active") {
      asset->active = n;
    } else {
      asset->seed = n;
    }
  } else if (a == "--active-weight") {
    const std::string v = list.value(a, "a weight");
    char* end = nullptr;
    const float w = std::strtof(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(w) || w == 0.0f) {
      throw UsageError("--active-weight needs a finite, nonzero number (--active 0 sets every weight to zero)");
    }
    asset->activeWeight = w;
  } else if (a == "--unskinned") {
    asset->unskinned = true;
  } else {
    asset->animate = true;
  }
  return true;
}

// The workload when none is named: the bundled head, animated unless posed otherwise.
WorkloadArg defaultHead(bool animate) {
  WorkloadArg w;
  w.asset = AssetSpec{};
  w.asset->path = SPARSEMORPH_BUNDLED_ASSET;
  w.asset->animate = animate;
  w.name = "head";
  return w;
}

// Workload options: --asset, --procedural, --preset, --sweep. `asset` follows the last --asset.
bool parseWorkloadOption(const std::string& a, ArgumentList& list, Args& args, AssetSpec*& asset) {
  if (a == "--asset") {
    const std::string v = list.value(a, "a file");
    WorkloadArg w;
    w.asset = AssetSpec{};
    w.asset->path = v;
    w.name = std::filesystem::path(v).filename().string();
    args.workloads.push_back(std::move(w));
    asset = &*args.workloads.back().asset;
  } else if (a == "--procedural") {
    WorkloadArg w;
    w.procedural = parseProcedural(list.value(a, "a spec"), *presetSpec("face-50"));
    w.name = "procedural";
    args.workloads.push_back(std::move(w));
  } else if (a == "--preset") {
    const std::string name = list.value(a, "a name");
    for (const std::string& n : name == "all" ? presetNames() : std::vector<std::string>{name}) {
      const auto spec = presetSpec(n);
      if (!spec) {
        std::string names;
        for (const std::string& p : presetNames()) names += p + ", ";
        throw UsageError("unknown --preset '" + n + "' (" + names + "all)");
      }
      args.workloads.push_back({n, spec, std::nullopt});
    }
  } else if (a == "--sweep") {
    const std::string text = list.value(a, "KEY=V1,V2,...");
    const auto eq = text.find('=');
    if (eq == std::string::npos) throw UsageError("--sweep takes KEY=V1,V2,...");
    args.sweepKey = text.substr(0, eq);
    args.sweepValues = splitList(text.substr(eq + 1));
    if (args.sweepKey != "active" && args.sweepKey != "density" && args.sweepKey != "vertices") {
      throw UsageError("--sweep: unknown key '" + args.sweepKey + "' (active, density, vertices)");
    }
    if (args.sweepValues.empty()) throw UsageError("--sweep " + args.sweepKey + " has no values");
  } else {
    // Pose options before any workload pose the default head (not animated, but for the
    // options that leave the pose alone).
    if (!asset && args.workloads.empty() && isAssetOption(a)) {
      const bool keepsAnimation = a == "--epsilon" || a == "--unskinned" || a == "--animation" || a == "--animate";
      args.workloads.push_back(defaultHead(keepsAnimation));
      asset = &*args.workloads.back().asset;
    }
    return parseAssetOption(a, list, asset);
  }
  return true;
}

// --compare and its options.
bool parseCompareOption(const std::string& a, ArgumentList& list, Args& args) {
  CompareOptions& o = args.compareOptions;
  if (a == "--compare") {
    args.compare = list.values(a, "BASE.json [NEW.json]");
    if (args.compare.size() > 2) throw UsageError("--compare takes BASE.json and at most one NEW.json");
    return true;
  }
  if (a == "--figure") {
    o.figure = list.value(a, "wall or gpu");
    if (o.figure != "wall" && o.figure != "gpu") throw UsageError("--figure takes wall or gpu, not '" + o.figure + "'");
  } else if (a == "--alpha") {
    o.alpha = sm::cli::parseFloat(a, list.value(a, "a number in (0, 0.5]"), "a number in (0, 0.5]");
    if (!(o.alpha > 0.0 && o.alpha <= 0.5)) throw UsageError("--alpha takes a number in (0, 0.5], a significance level");
  } else if (a == "--fail-on-slower") {
    const float pct = sm::cli::parseFloat(a, list.value(a, "a per cent"), "a per cent >= 0");
    if (!(pct >= 0.0f)) throw UsageError("--fail-on-slower takes a per cent >= 0 (5 for 5%)");
    o.failOnSlowerPercent = pct;
  } else if (a == "--allow-different-devices") {
    o.allowDifferentDevices = true;
  } else if (a == "--compare-json") {
    args.compareJson = list.value(a, "a file");
  } else {
    return false;
  }
  args.compareOptionGiven = true;
  return true;
}

// Methods, measurement and output options.
bool parseRunOption(const std::string& a, ArgumentList& list, Args& args) {
  if (a == "--methods") {
    args.run.methods.clear();
    for (const std::string& name : splitList(list.value(a, "a list"))) {
      if (!sm::isMorphMethodName(name)) {
        throw UsageError("unknown method '" + name + "' (" + sm::morphMethodNames(", ", true) + ")");
      }
      args.run.methods.push_back(name);
    }
  } else if (a == "--dense-binding") {
    const std::string b = list.value(a, "all or active");
    if (b != "all" && b != "active") throw UsageError("--dense-binding takes all or active, not '" + b + "'");
    args.run.binding = b == "all" ? sm::AttributeBinding::AllTargets : sm::AttributeBinding::ActiveTargets;
  } else if (a == "--dense-layout") {
    const std::string b = list.value(a, "classic or packed");
    if (b != "classic" && b != "packed") throw UsageError("--dense-layout takes classic or packed, not '" + b + "'");
    args.run.layout = b == "classic" ? sm::AttributeLayout::Classic : sm::AttributeLayout::Packed;
  } else if (a == "--threads" || a == "--frames" || a == "--warmup") {
    const char* what = a == "--frames" ? "an integer from 1 to 100000" : a == "--warmup" ? "an integer from 0 to 100000"
                                                                                       : "a count (0: every core)";
    const std::string v = list.value(a, what);
    const std::uint32_t n = sm::cli::parseCount(a, v, what);
    if ((a == "--frames" && (n == 0 || n > 100000)) || (a == "--warmup" && n > 100000)) {
      throw UsageError(a + " takes " + what + ", not '" + v + "'");
    }
    (a == "--threads" ? args.run.cpuThreads : a == "--frames" ? args.run.frames : args.run.warmup) = n;
  } else if (a == "--json" || a == "--csv" || a == "--html") {
    (a == "--json" ? args.json : a == "--csv" ? args.csv : args.html) = list.value(a, "a file");
  } else if (a == "--quiet") {
    args.run.progress = false;
  } else if (a == "--no-auto") {
    args.noAuto = true;
  } else if (a == "--unbatched") {
    args.run.unbatched = true;
  } else if (a == "--instances") {
    const std::string v = list.value(a, "an integer from 1 to 4096");
    args.instances = sm::cli::parseCount(a, v, "an integer from 1 to 4096");
    if (args.instances == 0 || args.instances > 4096) throw UsageError("--instances takes an integer from 1 to 4096, not '" + v + "'");
  } else if (a == "--list-devices") {
    args.listDevices = true;
  } else {
    return sm::cli::parseSharedOption(a, list, {nullptr, &args.run.render, &args.context});
  }
  return true;
}

// Two workloads of one name (two --procedural) become "name", "name #2", ...: the JSON, --compare
// and the page tell workloads apart by name.
void uniqueNames(std::vector<WorkloadArg>& workloads) {
  std::map<std::string, int> seen;
  for (WorkloadArg& w : workloads) {
    const int n = ++seen[w.name];
    if (n > 1) w.name += " #" + std::to_string(n);
  }
}

// The defaults (every method; the bundled asset, animated) and the sweep's copies of the last workload.
void finishArgs(Args& args) {
  if (args.run.methods.empty()) {
    for (const sm::MethodInfo& m : sm::morphMethods()) args.run.methods.emplace_back(m.name);
  }
  if (args.workloads.empty()) args.workloads.push_back(defaultHead(true));
  uniqueNames(args.workloads);
  if (args.sweepKey.empty()) return;
  const WorkloadArg base = args.workloads.back();
  args.workloads.pop_back();
  for (const std::string& value : args.sweepValues) {
    WorkloadArg w = base;
    w.name = base.name + " " + args.sweepKey + "=" + value;
    if (w.asset) {
      if (args.sweepKey != "active") throw UsageError("--sweep " + args.sweepKey + " needs a procedural workload, not an asset");
      w.asset->active = sm::cli::parseCount("--sweep active", value, "a count");
    } else {
      w.procedural = parseProcedural(args.sweepKey + "=" + value, *w.procedural);
    }
    args.workloads.push_back(std::move(w));
  }
}

// Throws UsageError (or sparsemorph::Error from a procedural spec) for bad arguments.
void parse(int argc, char** argv, Args& args) {
  ArgumentList list(argc, argv);
  AssetSpec* asset = nullptr;  // the last --asset, which pose options apply to
  while (!list.empty()) {
    const std::string a = list.take();
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    }
    if (parseWorkloadOption(a, list, args, asset) || parseCompareOption(a, list, args) || parseRunOption(a, list, args)) {
      continue;
    }
    throw UsageError("unknown argument '" + a + "'");
  }
  if (args.compareOptionGiven && args.compare.empty()) throw UsageError("--figure, --alpha, --fail-on-slower, "
                                                                        "--allow-different-devices and --compare-json go with --compare");
  if (args.compare.size() == 2 && !args.workloads.empty()) {
    throw UsageError("--compare BASE.json NEW.json compares two files and runs nothing: drop the workloads, or NEW.json");
  }
  finishArgs(args);
}

void writePage(const std::string& file, const std::string& page) {
  std::ofstream(file) << page;
  if (!std::ifstream(file)) throw sm::Error(file + ": cannot write the HTML file");
}

// The comparison printed (and written with --compare-json); 1 when it fails --fail-on-slower.
int compared(const Args& args, const nlohmann::json& base, const nlohmann::json& next, const std::string& nextName) {
  const RunComparison c = compareRuns(base, args.compare[0], next, nextName, args.compareOptions);
  printComparison(std::cout, c, args.compareOptions);
  if (!args.compareJson.empty()) {
    std::ofstream(args.compareJson) << comparisonJson(c, args.compareOptions);
    if (!std::ifstream(args.compareJson)) throw sm::Error(args.compareJson + ": cannot write the JSON file");
  }
  if (!args.html.empty()) writePage(args.html, benchmarkPage(next, &base, args.compareOptions.figure));
  if (c.failsGate) std::fprintf(stderr, "morphbench: a method got slower than --fail-on-slower allows\n");
  return c.failsGate ? 1 : 0;
}

int run(const Args& args, const std::string& command) {
  if (args.compare.size() == 2) return compared(args, readRun(args.compare[0]), readRun(args.compare[1]), args.compare[1]);
  const std::optional<nlohmann::json> base =
      args.compare.empty() ? std::nullopt : std::optional<nlohmann::json>(readRun(args.compare[0]));  // before the run
  if (args.listDevices) {
    for (const auto& d : sm::Context::listDevices()) std::puts(d.c_str());
    return 0;
  }
  sm::Context context(args.context);
  RunInfo info{context.deviceName(), context.driverDescription(), command, args.run};
  std::cout << "morphbench on " << info.device << " (" << info.driver << ")"
            << (context.validationEnabled() ? ", validation on" : "") << "\n"
            << "   " << args.run.warmup << " warm-up + " << args.run.frames
            << " measured frames per method, interleaved; " << args.run.render.width << "x" << args.run.render.height
            << "; medians of GPU timestamps\n";
  RunOptions options = args.run;
  sm::CostModel model;
  if (!args.noAuto) {
    if (options.progress) std::fprintf(stderr, "[morphbench] the cost model for auto: %s\n", sm::costModelCachePath(context.device()).c_str());
    bool calibrated = false;
    try {
      model = sm::loadOrCalibrateCostModel(context.device(), &calibrated);
      options.costModel = &model;
    } catch (const sm::Error& e) {  // the benchmark itself does not need it
      std::fprintf(stderr, "morphbench: no auto report: the cost model could not be calibrated: %s\n", e.what());
    }
    if (calibrated && options.progress) std::fprintf(stderr, "[morphbench] calibrated it now (once per device)\n");
  }
  std::vector<WorkloadResult> results;
  int status = 0;
  for (const WorkloadArg& w : args.workloads) {
    const auto workload = w.asset ? Workload::asset(w.name, *w.asset) : Workload::procedural(w.name, *w.procedural);
    workload->replicate(args.instances);
    results.push_back(runWorkload(context, *workload, options));
    printTable(std::cout, results.back());
    std::cout.flush();
    for (const MethodResult& m : results.back().methods) {
      // The floor draws no morph at all, and an attribute method that left targets out drew a subset.
      const bool expected = m.method == kFloorMethod || m.droppedTargets > 0;
      if (m.skipped.empty() && !m.withinBound && !expected) status = 1;
    }
  }
  if (!args.sweepKey.empty()) printSweepSummary(std::cout, results, args.sweepKey);
  if (!args.json.empty()) {
    std::ofstream(args.json) << toJson(info, results);
    if (!std::ifstream(args.json)) throw sm::Error(args.json + ": cannot write the JSON file");
  }
  if (!args.csv.empty()) {
    std::ofstream(args.csv) << toCsv(info, results);
    if (!std::ifstream(args.csv)) throw sm::Error(args.csv + ": cannot write the CSV file");
  }
  if (context.validationEnabled() && (context.validationErrors() > 0 || context.validationWarnings() > 0)) {
    std::fprintf(stderr, "morphbench: the validation layer reported %u errors and %u warnings\n",
                 context.validationErrors(), context.validationWarnings());
    status = 1;
  }
  if (status == 1) std::fprintf(stderr, "morphbench: a result fell outside the stated precision (see the table)\n");
  const nlohmann::json thisRun = nlohmann::json::parse(toJson(info, results));
  if (!args.html.empty() && !base) writePage(args.html, benchmarkPage(thisRun, nullptr, args.compareOptions.figure));
  if (base) status = std::max(status, compared(args, *base, thisRun, "this run"));
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  sparsemorph::retainFreedHostMemory();  // lavapipe's per-draw buffers (host_allocator.h)
  Args args;
  std::string command = "morphbench";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  return sm::cli::runTool("morphbench", [&] { parse(argc, argv, args); }, [&] { return run(args, command); });
}
