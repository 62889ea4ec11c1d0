// morphbench: dense versus sparse morphing, measured. Runs every method (none, sparse,
// dense-compute, dense-attribute, cpu) on each workload with GPU timestamps, checks every method's
// result against the CPU reference and prints a table; --json / --csv keep every figure.
// Exit code: 0 done, 1 a method's result fell outside the stated precision or the validation layer
// reported something, 2 bad arguments or set-up errors.
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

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
  std::string json;
  std::string csv;
  sm::ContextOptions context;
  bool listDevices = false;
};

void usage(std::FILE* out) {
  std::fputs(
      "usage: morphbench [WORKLOAD]... [--sweep KEY=V1,V2,...] [--methods LIST] [options]\n"
      "Workloads (run in order; none given: the bundled asset, animated):\n"
      "  --asset FILE [--targets DIR | A.obj ...]  a .gltf/.glb, or a base .obj and its targets; pose by\n"
      "        [--active K [--active-weight W]] [--seed S] [--weight NAME=W]... [--weight-index I=W]...\n"
      "        [--time T]"
      " [--animate] [--animation NAME] (these apply to the last --asset)\n"
      "  --procedural vertices=N,targets=T,density=D,active=K,seed=S,weight=W  (any subset; face-50 for\n"
      "        the rest; without weight=, the active targets get random weights in [-0.5, 1.5])\n"
      "  --preset face-14|face-50|crowd|large|all\n"
      "  --sweep active=0,1,2,4,...|density=0.02,0.05,...|vertices=...  copies of the last workload\n"
      "        (active also works on an asset; density and vertices need a procedural one)\n"
      "Methods:  --methods none,sparse,dense-compute,dense-attribute,cpu (default: all)\n"
      "          --dense-binding all|active  dense-attribute binds every target (the classic way, default)\n"
      "                                      or only the active ones (three.js)\n"
      "          --threads N   threads of the cpu method (default: every core)\n"
      "Measurement: --frames N (100) --warmup N (10) --size WxH (512x512)\n"
      "Output:   a table on stdout; --json FILE, --csv FILE; --quiet drops the progress on stderr\n"
      "Device:   --device NAME|INDEX (default lavapipe, or SPARSEMORPH_DEVICE) --validation --list-devices\n",
      out);
}

bool parseUnsigned(const char* text, std::uint32_t& out) {
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0' || v < 0 || v > 0xFFFFFFFFll) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool parseFloat(const char* text, float& out) {
  char* end = nullptr;
  out = std::strtof(text, &end);
  return end != text && *end == '\0';
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "morphbench: %s\n", message.c_str());
  return 2;
}

int parse(int argc, char** argv, Args& args) {
  AssetSpec* asset = nullptr;  // the last --asset, which pose options apply to
  bool methodsGiven = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    auto need = [&](const char* what) -> const char* {
      if (!value) {
        std::fprintf(stderr, "morphbench: %s needs %s\n", a.c_str(), what);
        return nullptr;
      }
      ++i;
      return value;
    };
    auto needAsset = [&]() {
      if (!asset) std::fprintf(stderr, "morphbench: %s applies to an --asset, and none came before it\n", a.c_str());
      return asset != nullptr;
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (a == "--asset") {
      const char* v = need("a file");
      if (!v) return 2;
      WorkloadArg w;
      w.asset = AssetSpec{};
      w.asset->path = v;
      w.name = std::filesystem::path(v).filename().string();
      args.workloads.push_back(std::move(w));
      asset = &*args.workloads.back().asset;
    } else if (a == "--targets") {
      if (!needAsset()) return 2;
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) asset->objTargets.emplace_back(argv[++i]);
      if (asset->objTargets.empty()) return fail("--targets needs a directory or OBJ files");
    } else if (a == "--active" || a == "--seed") {
      const char* v = need("a count");
      std::uint32_t n = 0;
      if (!v || !parseUnsigned(v, n)) return fail(a + " needs a non-negative integer");
      if (!needAsset()) return 2;
      if (a == "--active")
        asset->active = n;
      else
        asset->seed = n;
    } else if (a == "--active-weight") {
      const char* v = need("a weight");
      float w = 0.0f;
      if (!v || !parseFloat(v, w) || !std::isfinite(w) || w == 0.0f) {
        return fail("--active-weight needs a finite, nonzero number (--active 0 sets every weight to zero)");
      }
      if (!needAsset()) return 2;
      asset->activeWeight = w;
    } else if (a == "--weight" || a == "--weight-index") {
      const char* v = need("NAME=VALUE");
      if (!v) return 2;
      if (!needAsset()) return 2;
      const std::string text = v;
      const auto eq = text.rfind('=');
      float w = 0.0f;
      if (eq == std::string::npos || eq == 0 || !parseFloat(text.c_str() + eq + 1, w)) {
        return fail(a + " takes NAME=VALUE, not '" + text + "'");
      }
      if (a == "--weight") {
        asset->pose.namedWeights.emplace_back(text.substr(0, eq), w);
      } else {
        std::uint32_t index = 0;
        if (!parseUnsigned(text.substr(0, eq).c_str(), index)) return fail("--weight-index takes I=VALUE");
        asset->pose.indexedWeights.emplace_back(index, w);
      }
    } else if (a == "--time") {
      const char* v = need("seconds");
      float t = 0.0f;
      if (!v || !parseFloat(v, t)) return fail("--time takes seconds");
      if (!needAsset()) return 2;
      asset->pose.time = t;
    } else if (a == "--animate") {
      if (!needAsset()) return 2;
      asset->animate = true;
    } else if (a == "--animation") {
      const char* v = need("a name");
      if (!v || !needAsset()) return 2;
      asset->pose.animation = v;
    } else if (a == "--procedural") {
      const char* v = need("a spec");
      if (!v) return 2;
      WorkloadArg w;
      w.procedural = parseProcedural(v, *presetSpec("face-50"));
      w.name = "procedural";
      args.workloads.push_back(std::move(w));
    } else if (a == "--preset") {
      const char* v = need("a name");
      if (!v) return 2;
      const std::string name = v;
      std::vector<std::string> names = name == "all" ? presetNames() : std::vector<std::string>{name};
      for (const std::string& n : names) {
        const auto spec = presetSpec(n);
        if (!spec) return fail("unknown --preset '" + n + "' (face-14, face-50, crowd, large, all)");
        args.workloads.push_back({n, spec, std::nullopt});
      }
    } else if (a == "--sweep") {
      const char* v = need("KEY=V1,V2,...");
      if (!v) return 2;
      const std::string text = v;
      const auto eq = text.find('=');
      if (eq == std::string::npos) return fail("--sweep takes KEY=V1,V2,...");
      args.sweepKey = text.substr(0, eq);
      args.sweepValues = splitList(text.substr(eq + 1));
      if (args.sweepKey != "active" && args.sweepKey != "density" && args.sweepKey != "vertices") {
        return fail("--sweep: unknown key '" + args.sweepKey + "' (active, density, vertices)");
      }
      if (args.sweepValues.empty()) return fail("--sweep " + args.sweepKey + " has no values");
    } else if (a == "--methods") {
      const char* v = need("a list");
      if (!v) return 2;
      args.run.methods.clear();
      for (const std::string& name : splitList(v)) {
        const auto m = sm::parseMorphMethod(name);
        if (!m) return fail("unknown method '" + name + "' (none, sparse, dense-compute, dense-attribute, cpu)");
        args.run.methods.push_back(*m);
      }
      methodsGiven = true;
    } else if (a == "--dense-binding") {
      const char* v = need("all or active");
      if (!v) return 2;
      const std::string b = v;
      if (b == "all")
        args.run.binding = sm::AttributeBinding::AllTargets;
      else if (b == "active")
        args.run.binding = sm::AttributeBinding::ActiveTargets;
      else
        return fail("--dense-binding takes all or active, not '" + b + "'");
    } else if (a == "--threads" || a == "--frames" || a == "--warmup") {
      const char* v = need("a count");
      std::uint32_t n = 0;
      if (!v || !parseUnsigned(v, n)) return fail(a + " needs a non-negative integer");
      if (a == "--threads") args.run.cpuThreads = n;
      if (a == "--frames") {
        if (n == 0 || n > 100000) return fail("--frames must be 1 to 100000");
        args.run.frames = n;
      }
      if (a == "--warmup") {
        if (n > 100000) return fail("--warmup must be at most 100000");
        args.run.warmup = n;
      }
    } else if (a == "--size") {
      const char* v = need("WxH");
      unsigned w = 0, h = 0;
      char tail = 0;
      if (!v || std::sscanf(v, "%ux%u%c", &w, &h, &tail) != 2 || w == 0 || h == 0 || w > 16384 || h > 16384) {
        return fail("--size takes WxH, each 1 to 16384");
      }
      args.run.render.width = w;
      args.run.render.height = h;
    } else if (a == "--json" || a == "--csv") {
      const char* v = need("a file");
      if (!v) return 2;
      (a == "--json" ? args.json : args.csv) = v;
    } else if (a == "--quiet") {
      args.run.progress = false;
    } else if (a == "--validation") {
      args.context.validation = sm::Validation::On;
    } else if (a == "--list-devices") {
      args.listDevices = true;
    } else if (a == "--device") {
      const char* v = need("a name or index");
      if (!v) return 2;
      std::uint32_t index = 0;
      if (parseUnsigned(v, index))
        args.context.deviceIndex = static_cast<int>(index);
      else
        args.context.deviceName = v;
    } else {
      std::fprintf(stderr, "morphbench: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (!methodsGiven) {
    const auto all = sm::allMorphMethods();
    args.run.methods.assign(all.begin(), all.end());
  }
  if (args.workloads.empty()) {
    WorkloadArg w;
    w.asset = AssetSpec{};
    w.asset->path = SPARSEMORPH_BUNDLED_ASSET;
    w.asset->animate = true;
    w.name = "head";
    args.workloads.push_back(std::move(w));
  }
  if (!args.sweepKey.empty()) {
    // The sweep replaces the last workload by one copy per value.
    const WorkloadArg base = args.workloads.back();
    args.workloads.pop_back();
    for (const std::string& value : args.sweepValues) {
      WorkloadArg w = base;
      w.name = base.name + " " + args.sweepKey + "=" + value;
      if (w.asset) {
        std::uint32_t n = 0;
        if (args.sweepKey != "active")
          return fail("--sweep " + args.sweepKey + " needs a procedural workload, not an asset");
        if (!parseUnsigned(value.c_str(), n)) return fail("--sweep active: '" + value + "' is not a count");
        w.asset->active = n;
      } else {
        w.procedural = parseProcedural(args.sweepKey + "=" + value, *w.procedural);
      }
      args.workloads.push_back(std::move(w));
    }
  }
  return 0;
}

int run(const Args& args, const std::string& command) {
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
  std::vector<WorkloadResult> results;
  int status = 0;
  for (const WorkloadArg& w : args.workloads) {
    const auto workload = w.asset ? Workload::asset(w.name, *w.asset) : Workload::procedural(w.name, *w.procedural);
    results.push_back(runWorkload(context, *workload, args.run));
    printTable(std::cout, results.back());
    std::cout.flush();
    for (const MethodResult& m : results.back().methods) {
      const bool expected =
          m.method == sm::MorphMethod::None || (m.method == sm::MorphMethod::DenseAttribute && m.droppedTargets > 0);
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
  return status;
}

}  // namespace

// lavapipe allocates its per-draw vertex buffers with malloc. With glibc's defaults, buffers of
// more than 128 KiB are mmap'ed fresh and unmapped again every frame, and the page faults cost
// more than the draw itself (perf: 30% of the time in the kernel's fault handler; a 25k-vertex
// draw took 40 ms instead of 9). Keeping freed memory in the process measures the work instead.
void keepFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  mallopt(M_TOP_PAD, 64 << 20);
}

int main(int argc, char** argv) {
  keepFreedMemory();
  Args args;
  try {
    if (const int rc = parse(argc, argv, args); rc != 0) return rc;
    std::string command = "morphbench";
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    return run(args, command);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "morphbench: %s\n", e.what());
    return 2;
  }
}
