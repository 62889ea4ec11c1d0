#pragma once
// Measuring the cost model behind `auto` (methods/cost_model.h) on a device, and its cache.
//
// What each method adds to a frame depends on the device far more than on theory, so the model
// is fitted per device from frames it draws: a few procedural meshes, every candidate method the
// device can run (MethodInfo::cost, ::needs) against the floor, interleaved rounds. Calibrating
// takes a few seconds; the model is cached per device and driver and reused by every tool.
#include <filesystem>
#include <span>
#include <vector>

#include "sparsemorph/methods/cost_model.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Measures the calibration workloads on `device` (blocking, a few seconds on lavapipe).
CostModel calibrateCostModel(const GpuDevice& device);

// $SPARSEMORPH_CACHE_DIR, else $XDG_CACHE_HOME/sparsemorph, else $HOME/.cache/sparsemorph, plus
// a file name made from the device and driver.
std::filesystem::path costModelCachePath(const GpuDevice& device);
// The cached model of this device, or a fresh calibration written to the cache (a cache that
// cannot be written is not an error: the model is then measured again next time). `calibrated`
// says which it was.
CostModel loadOrCalibrateCostModel(const GpuDevice& device, bool* calibrated = nullptr);

// `auto` decided by a trial on the caller's own meshes: the model shortlists the candidates
// predicted within `shortlistRatio` of the cheapest (at most `maxCandidates`), and interleaved
// rounds of frames of each and of the floor method on these meshes and poses pick the lowest
// median added cost (wall clock, submit to fence, plus setWeights' host time, less the floor's
// frame of the same round). Rounds stop after `budgetSeconds` once `minRounds` are done. The
// model is fitted on procedural meshes; on lavapipe it misjudged small faces and scenes of
// several meshes by up to 1.6x where two methods were close (benchmarks/RESULTS.md).
// An idle pose (no active target in any setup: the sparse methods record nothing) is taken as
// predicted: there every method is within noise of zero.
struct TrialOptions {
  double shortlistRatio = 10.0;  // the model underrated sparse-vertex 10x on a 64-target mesh
  std::uint32_t maxCandidates = 3;
  int warmup = 3;
  // 41 rounds pick right on lavapipe where 9-25 did not: a frame there varies by +-2 ms, and two
  // methods 0.3 ms apart need that many to be told apart.
  int rounds = 41;
  int minRounds = 21;
  // Past `rounds`, while the two cheapest are not told apart (the median of their round-by-round
  // difference at most `apartErrors` standard errors of it) or one is measured below the floor,
  // up to `maxRounds` within the budget: the close calls get the rounds, the clear ones end early.
  // Still not told apart, the model's prediction decides between the two.
  int maxRounds = 121;
  double apartErrors = 1.5;
  double budgetSeconds = 3.0;
  // The frames the morph will be drawn into: a method's added cost depends on how much raster
  // work its vertex stage or its host time overlaps (on lavapipe a rig's dense-attribute cost
  // at 128x128 was a third of its cost at 512x512).
  RenderSettings render;
  // Per round, the weights of every setup (cycled through); empty: each setup's typicalWeights.
  std::vector<std::vector<std::vector<float>>> poses;
  // Per setup, how it is drawn (transform, material, texture, skin and joints; the trial sets
  // `morph`); empty: untextured at the origin. Fragment work and texture reads change what a
  // method's vertex stage or host time costs the frame.
  std::vector<DrawItem> items;
};
// Throws Error where `setups` is empty. A single shortlisted candidate is taken as predicted.
MethodChoice chooseMethodByTrial(const GpuDevice& device, const CostModel& model, std::span<const MethodSetup> setups,
                                 const TrialOptions& options = {});

}  // namespace sparsemorph
