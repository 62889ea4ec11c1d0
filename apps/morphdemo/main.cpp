// morphdemo: morphs a procedural face-sized mesh on the GPU with the sparse evaluator, checks the
// result against the CPU reference and prints what it did. Exit code 0 when within the stated
// precision, 1 when not or on a device error, 2 on bad arguments (cli::runTool).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include "cli_options.h"
#include "host_allocator.h"
#include "sparse_inspection.h"

namespace {

struct Args {
  sparsemorph::ProceduralParams mesh{};
  std::uint32_t active = 8;
  std::uint32_t frames = 20;
  sparsemorph::ContextOptions context{};
  bool listDevices = false;
};

void usage() {
  std::puts(
      "usage: morphdemo [--vertices N] [--targets T] [--density D] [--active K] [--seed S]\n"
      "                 [--frames F] [--device NAME|INDEX] [--validation] [--list-devices]\n"
      "Morphs a procedural mesh (default 25000 vertices, 50 targets, 8% density, 8 active) on the\n"
      "GPU (lavapipe unless --device or SPARSEMORPH_DEVICE says otherwise) and checks it against\n"
      "the CPU reference.");
}

using sparsemorph::cli::ArgumentList;
using sparsemorph::cli::UsageError;

// Throws UsageError for a bad argument; --device and --validation are the shared options.
void parse(int argc, char** argv, Args& args) {
  ArgumentList list(argc, argv);
  while (!list.empty()) {
    const std::string a = list.take();
    if (a == "--help" || a == "-h") {
      usage();
      std::exit(0);
    }
    if (sparsemorph::cli::parseSharedOption(a, list, {nullptr, nullptr, &args.context})) continue;
    if (a == "--density") {
      args.mesh.density = sparsemorph::cli::parseFloat(a, list.value(a, "a number"));
      continue;
    }
    std::uint32_t* count = a == "--vertices" ? &args.mesh.vertices
                           : a == "--targets" ? &args.mesh.targets
                           : a == "--active"  ? &args.active
                           : a == "--frames"  ? &args.frames
                                              : nullptr;
    if (count) {
      *count = sparsemorph::cli::parseCount(a, list.value(a, "a number"));
    } else if (a == "--seed") {
      args.mesh.seed = sparsemorph::cli::parseCount(a, list.value(a, "a number"));
    } else if (a == "--list-devices") {
      args.listDevices = true;
    } else {
      usage();
      throw UsageError("unknown argument '" + a + "'");
    }
  }
}

double mib(std::uint64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

struct Accuracy {
  double maxPosition = 0.0;
  double maxNormal = 0.0;
  bool within = true;
};

Accuracy accuracyOf(const std::vector<sparsemorph::MorphVertex>& out, const sparsemorph::ReferencePose& ref,
                    const sparsemorph::PrecisionBound& bound) {
  Accuracy a;
  for (std::size_t v = 0; v < out.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      a.maxPosition = std::max(a.maxPosition, std::fabs(out[v].position[c] - ref.positions[v][c]));
      a.within = a.within && sparsemorph::withinPrecision(out[v].position[c], ref.positions[v][c], bound.position);
      a.maxNormal = std::max(a.maxNormal, std::fabs(out[v].normal[c] - ref.normals[v][c]));
    }
  }
  return a;
}

int run(const Args& args) {
  using namespace sparsemorph;
  if (args.listDevices) {
    for (const auto& d : Context::listDevices()) std::puts(d.c_str());
    return 0;
  }
  const MorphMesh mesh = makeProceduralMesh(args.mesh);
  const std::vector<float> weights = makeRandomWeights(mesh.targetCount(), args.active, args.mesh.seed + 1);
  Context context(args.context);
  MorphEvaluator evaluator(context.device(), mesh);
  MorphInstance instance = evaluator.createInstance();

  std::printf("device      %s (%s)%s\n", context.deviceName().c_str(), context.driverDescription().c_str(),
              context.validationEnabled() ? ", validation on" : "");
  std::printf("mesh        %s\n", mesh.name.c_str());
  std::printf("            %u vertices, %u targets, %llu sparse deltas\n", mesh.vertexCount(), mesh.targetCount(),
              static_cast<unsigned long long>(mesh.totalDeltaCount()));
  const EvaluatorMemory memory = evaluator.memory();
  const std::uint64_t dense = std::uint64_t(mesh.vertexCount()) * mesh.targetCount() * 2 * sizeof(glm::vec3);
  std::printf(
      "storage     sparse deltas %.2f MiB in %u binding(s); dense fp32 position+normal would be %.2f MiB (%.1fx)\n",
      mib(memory.deltaBytes), memory.segments, mib(dense),
      memory.deltaBytes ? static_cast<double>(dense) / static_cast<double>(memory.deltaBytes) : 0.0);

  // Wall time of one evaluation including submit + wait, median of `frames` runs.
  auto medianEvaluationMs = [&](const RecordOptions& options) {
    std::vector<double> ms;
    for (std::uint32_t f = 0; f < std::max(args.frames, 1u); ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd, options); });
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return median(ms);
  };

  // 1. All weights zero: the output must be the base, bit for bit.
  instance.setWeights(std::vector<float>(mesh.targetCount(), 0.0f));
  const double zeroMs = medianEvaluationMs({.finalize = false});
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const auto rest = instance.readOutput();
  bool restExact = true;
  for (std::uint32_t v = 0; v < mesh.vertexCount() && restExact; ++v) {
    restExact = std::memcmp(rest[v].position, &mesh.positions[v], 12) == 0 &&
                std::memcmp(rest[v].normal, &mesh.normals[v], 12) == 0;
  }
  std::printf("zero pose   %s\n", restExact ? "output equals the base exactly" : "OUTPUT DIFFERS FROM THE BASE");

  // 2. A pose with `active` targets at random weights in [-0.5, 1.5].
  instance.setWeights(weights);
  const double poseMs = medianEvaluationMs({.finalize = false});
  const double poseFinalizedMs = medianEvaluationMs({});
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const MorphStateInfo state = SparseInspection::readState(instance);
  const auto out = instance.readOutput();
  const ReferencePose ref = evaluateReference(mesh, weights);
  const PrecisionBound bound = precisionBound(mesh, weights);
  const Accuracy accuracy = accuracyOf(out, ref, bound);
  const double maxPosition = accuracy.maxPosition;
  const double maxNormal = accuracy.maxNormal;
  const bool within = accuracy.within;
  std::printf("pose        %u active targets (GPU compaction found %u), %u active deltas, %u workgroups\n", args.active,
              state.activeCount, state.activeDeltaCount, state.workgroupCount);
  std::printf("accuracy    max |position - reference| %.3g (guaranteed <= %.3g), max |normal - reference| %.3g\n",
              maxPosition, bound.position, maxNormal);
  std::printf("time        median wall ms per evaluation incl. submit+wait (%u runs): accumulate %.3f,\n"
              "            accumulate + finalize %.3f, all weights zero %.3f (morphbench gives GPU timestamps)\n",
              std::max(args.frames, 1u), poseMs, poseFinalizedMs, zeroMs);
  const bool ok = restExact && within && state.activeCount == std::min(args.active, mesh.targetCount());
  if (context.validationEnabled()) {
    std::printf("validation  %u errors, %u warnings\n", context.validationErrors(), context.validationWarnings());
  }
  std::printf("result      %s\n", ok ? "PASS: GPU matches the CPU reference within the stated precision" : "FAIL");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  sparsemorph::retainFreedHostMemory();  // lavapipe's per-draw buffers (host_allocator.h)
  Args args;
  return sparsemorph::cli::runTool("morphdemo", [&] { parse(argc, argv, args); }, [&] { return run(args); });
}
