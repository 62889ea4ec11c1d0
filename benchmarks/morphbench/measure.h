#pragma once
// Runs every method on one workload: warm-up frames, then measured frames interleaved across the
// methods (frame f of every method runs before frame f + 1 of any, so drift in a shared machine's
// speed hits all methods alike), then one correctness check per method against the CPU reference.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include "reference_probe.h"
#include "stats.h"
#include "workload.h"

namespace morphbench {

// The methods morphbench's report gives a role: the floor every cost is measured from, the
// classic baseline the ratios are against, and the method this project is about.
inline constexpr const char* kFloorMethod = "none";
inline constexpr const char* kBaselineMethod = "dense-attribute";
inline constexpr const char* kSparseMethod = "sparse";

struct RunOptions {
  std::vector<std::string> methods;  // names from sparsemorph::morphMethods()
  std::uint32_t warmup = 10;
  std::uint32_t frames = 100;
  sparsemorph::RenderSettings render;
  sparsemorph::AttributeBinding binding = sparsemorph::AttributeBinding::AllTargets;
  sparsemorph::AttributeLayout layout = sparsemorph::AttributeLayout::Classic;
  unsigned cpuThreads = 0;  // 0: every core
  bool progress = true;     // on stderr
  // sparse: one evaluation per part instead of one batch for all (createMorphs), to compare.
  bool unbatched = false;
  const sparsemorph::CostModel* costModel = nullptr;  // set: report what --method auto would pick
};


struct MethodResult {
  std::string method;
  std::string skipped;  // why the method could not run this workload (then nothing else is set)
  Stats morph;          // GPU timestamps of the compute passes; host time for cpu
  Stats draw;           // GPU timestamps of the rendering
  Stats frame;          // morph + draw
  Stats wall;           // host: weights set + record + submit + wait (max: the worst frame after warm-up)
  double firstFrameWallMs = 0.0;  // frame 0 by wall clock: what it creates first (pipelines, uploads) included
  bool morphOnHost = false;
  // Median over frames of (this frame - none's frame of the same round): the morph's whole cost,
  // vertex-shader work included. 0 when none did not run.
  double morphCostMs = 0.0;
  // The same by wall clock (submit to fence, this frame's wall - none's of the same round): on
  // lavapipe a GPU timestamp is written at the next flush and can read low under load, so a cost
  // is trusted where the two agree (costsAgree: within 20%).
  double wallCostMs = 0.0;
  bool costsAgree = true;
  // Every round's cost (GPU and wall; the medians above are theirs), kept in --json so that two
  // runs can be compared (--compare).
  std::vector<double> costSamples, wallCostSamples;
  // The morph passes alone, back to back: 20 evaluations recorded in one command buffer, wall
  // time / 20, median of 7. lavapipe's timestamps are taken by its rasterizer threads, out of
  // step with its compute work, so this is the figure for compute throughput there.
  double morphBatchedMs = 0.0;
  std::uint64_t deviceBytes = 0;    // device memory the method needs beyond the shared base mesh
  std::uint64_t hostBytes = 0;      // host memory it reads per frame (cpu)
  std::uint64_t bytesPerFrame = 0;  // bytes the morph touches per frame (model, see RESULTS.md)
  std::uint32_t boundTargets = 0;   // dense-attribute: targets bound as attributes
  sparsemorph::TargetEncodings encodings;  // the sparse methods: targets as dense rows and as records
  std::uint64_t storedDeltas = 0;   // the workload's deltas (for bytes per stored delta)
  std::uint32_t droppedTargets = 0;
  double maxPositionError = 0.0;  // against the CPU reference, last measured frame's pose
  double maxNormalError = 0.0;
  double positionBound = 0.0;  // the stated precision for that pose
  bool withinBound = false;
  std::string note;
};

struct WorkloadResult {
  std::string name;
  std::string description;
  bool skinned = false;  // some part is skinned (morph, then skin)
  std::uint32_t vertices = 0;
  std::uint32_t targets = 0;
  std::uint32_t activeTargets = 0;
  std::uint64_t activeDeltas = 0;
  double density = 0.0;
  std::vector<MethodResult> methods;
  ReferenceResult reference;
  // --method auto on this workload: the cost model's pick, why, and its measured cost over the
  // best measured method's (1 = auto picked the best; 0 = the pick or the best was not measured).
  std::string autoMethod;
  std::string autoReason;
  std::string bestMethod;
  double autoVsBest = 0.0;
};

// Wall time per repetition of `record` recorded `batch` times into one command buffer (median
// over `repeats` submissions, after one warm-up).
double batchedMs(sparsemorph::Context& context, const std::function<void(VkCommandBuffer)>& record, std::uint32_t batch,
                 std::uint32_t repeats);

WorkloadResult runWorkload(sparsemorph::Context& context, const Workload& workload, const RunOptions& options);

}  // namespace morphbench
