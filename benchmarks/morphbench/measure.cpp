#include "measure.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>

#include <sparsemorph/render/interleaved_rounds.h>

namespace morphbench {

namespace sm = sparsemorph;

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// One method's morph for every part of the workload, and its samples.
struct MethodState {
  std::string method;
  std::string skipped;
  std::vector<std::unique_ptr<sm::MeshMorph>> morphs;  // one per part
  std::vector<sm::DrawItem> items;
  std::vector<double> morph, draw, frame, wall, wallCost;
  std::vector<double> cost;  // frame - none's frame, per round
  double firstWall = 0.0;    // frame 0, before any warm-up
};

// Active targets and the deltas they move in one part, for the weights of a frame.
std::pair<std::uint32_t, std::uint64_t> activeLoad(const sm::MorphMesh& mesh, const std::vector<float>& weights) {
  std::uint32_t targets = 0;
  std::uint64_t deltas = 0;
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    if (weights[t] == 0.0f || mesh.targets[t].deltas.empty()) continue;
    ++targets;
    deltas += mesh.targets[t].deltas.size();
  }
  return {targets, deltas};
}

}  // namespace

double batchedMs(sm::Context& context, const std::function<void(VkCommandBuffer)>& record, std::uint32_t batch,
                 std::uint32_t repeats) {
  std::vector<double> samples;
  for (std::uint32_t r = 0; r <= repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    context.submitAndWait([&](VkCommandBuffer cmd) {
      for (std::uint32_t i = 0; i < batch; ++i) record(cmd);
    });
    if (r > 0) samples.push_back(msSince(t0) / batch);
  }
  return statsOf(samples).median;
}

namespace {

using Progress = std::function<void(const std::string&)>;

// Per part, the mean active targets and deltas over the measured frames (the bytes model's load).
std::vector<std::pair<std::uint32_t, std::uint64_t>> meanLoads(const Workload& workload, const RunOptions& options) {
  const auto& parts = workload.parts();
  std::vector<std::pair<double, double>> sums(parts.size());
  std::uint32_t frames = 0;
  for (std::uint32_t f = options.warmup; f < options.warmup + options.frames; ++f, ++frames) {
    const auto weights = workload.weightsAt(f);
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const auto [targets, deltas] = activeLoad(*parts[p].mesh, weights[p]);
      sums[p].first += targets;
      sums[p].second += static_cast<double>(deltas);
    }
    if (!workload.animated()) {
      ++frames;
      break;
    }
  }
  std::vector<std::pair<std::uint32_t, std::uint64_t>> out;
  for (const auto& [targets, deltas] : sums) {
    out.emplace_back(static_cast<std::uint32_t>(std::lround(targets / frames)),
                     static_cast<std::uint64_t>(std::llround(deltas / frames)));
  }
  return out;
}

// The methods' settings from morphbench's flags (auto resolved by the cost model where named).
sm::MethodOptions methodOptionsOf(const RunOptions& options) {
  sm::MethodOptions out{.costModel = options.costModel};
  out.settings["dense-attribute"] = {
      {"binding", options.binding == sm::AttributeBinding::AllTargets ? "all" : "active"},
      {"layout", options.layout == sm::AttributeLayout::Classic ? "classic" : "packed"}};
  out.settings["cpu"] = {{"threads", std::to_string(options.cpuThreads)}};
  return out;
}

// One state per method, its morphs built for every part; a method that cannot hold the
// workload keeps the reason and is skipped.
std::vector<MethodState> createStates(const Workload& workload,
                                      const std::vector<const sm::GpuMesh*>& gpuMeshes,
                                      const RunOptions& options, const std::string& autoMethod,
                                      const Progress& progress) {
  const auto& parts = workload.parts();
  const sm::MethodOptions methodOptions = methodOptionsOf(options);
  const std::vector<std::vector<float>> typical = workload.weightsAt(0);  // what auto weighs
  std::vector<MethodState> states;
  for (const std::string& method : options.methods) {
    MethodState& m = states.emplace_back();
    m.method = method;
    try {
      std::vector<sm::MethodSetup> setups;
      for (std::size_t p = 0; p < parts.size(); ++p) {
        setups.push_back({*parts[p].mesh, *gpuMeshes[p], methodOptions, typical[p]});
      }
      // auto: the method the trial picked (autoChoice), where there was one.
      const std::string& create = method == sm::kAutoMethod && !autoMethod.empty() ? autoMethod : method;
      // Together: the sparse method evaluates every part (primitives, instances) in one batch,
      // unless --unbatched asks for one evaluation per part.
      if (options.unbatched) {
        for (const sm::MethodSetup& s : setups) m.morphs.push_back(sm::createMorph(create, s));
      } else {
        m.morphs = sm::createMorphs(create, setups);
      }
      for (std::size_t p = 0; p < parts.size(); ++p) {
        m.items.push_back({m.morphs[p].get(), parts[p].world, parts[p].baseColor, parts[p].texture,
                           parts[p].doubleSided, parts[p].skin});
      }
    } catch (const sm::Error& e) {
      m.skipped = e.what();
      m.morphs.clear();
      m.items.clear();
      progress(method + " skipped: " + e.what());
    }
  }
  return states;
}

// Warm-up, then measured frames: each round runs every method once, in a new order (seeded, so
// runs repeat): a method never always follows the same one, whose leftovers (caches, sleeping
// threads) would bias it. Returns the weights of the last frame.
std::vector<std::vector<float>> measureFrames(const sm::GpuDevice& device, const Workload& workload,
                                              std::vector<MethodState>& states, const RunOptions& options,
                                              const Progress& progress) {
  sm::OffscreenRenderer renderer(device, options.render);
  sm::Bounds framing;
  {
    const auto w = workload.weightsAt(0);
    const PartPoses poses = workload.posesAt(0);
    const auto& parts = workload.parts();
    for (std::size_t p = 0; p < parts.size(); ++p) {
      framing.add(parts[p].skin ? sm::skinnedBounds(*parts[p].mesh, *parts[p].skin, w[p], poses.joints[p])
                                : sm::conservativeBounds(*parts[p].mesh, w[p]).transformed(poses.worlds[p]));
    }
  }
  const std::uint32_t total = options.warmup + options.frames;
  auto lastReport = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> weights;
  PartPoses poses;  // this round's node transforms and joints (beforeRound)
  std::vector<MethodState*> running;  // the methods that could hold the workload
  std::vector<sm::RoundCandidate> candidates;
  for (MethodState& m : states) {
    if (!m.skipped.empty()) continue;
    running.push_back(&m);
    sm::RoundCandidate& c = candidates.emplace_back();
    for (const auto& morph : m.morphs) c.morphs.push_back(morph.get());
    c.items = m.items;
  }
  const auto samples = sm::measureInterleavedRounds(
      renderer, candidates, framing,
      {.warmup = options.warmup,
       .rounds = options.frames,
       .weights = [&](std::uint32_t, std::size_t part) { return std::span<const float>(weights[part]); },
       // The frame's weights, node transforms and joints, the same for every method (host work
       // outside the timed part, as an engine's animation system would have done it).
       // The poses live until the next round: the items' joints are spans into them.
       .beforeRound = [&](std::uint32_t f) {
         weights = workload.weightsAt(f);
         poses = workload.posesAt(f);
         for (sm::RoundCandidate& c : candidates) {
           for (std::size_t p = 0; p < c.items.size(); ++p) {
             c.items[p].model = poses.worlds[p];
             c.items[p].joints = poses.joints[p];
           }
         }
         if (msSince(lastReport) > 2000.0) {
           lastReport = std::chrono::steady_clock::now();
           progress("frame " + std::to_string(f + 1) + " of " + std::to_string(total));
         }
       }});
  const sm::CandidateSamples* floor = nullptr;
  for (std::size_t k = 0; k < running.size(); ++k) {
    if (running[k]->method == kFloorMethod) floor = &samples[k];
  }
  for (std::size_t k = 0; k < running.size(); ++k) {
    MethodState& m = *running[k];
    m.firstWall = samples[k].first.wallMs();
    for (std::size_t r = 0; r < samples[k].rounds.size(); ++r) {
      const sm::RoundSample& t = samples[k].rounds[r];
      m.morph.push_back(t.morphMs());
      m.draw.push_back(t.timings.drawMs);
      m.frame.push_back(t.frameMs());
      m.wall.push_back(t.wallMs());
      if (floor) {
        m.cost.push_back(t.frameMs() - floor->rounds[r].frameMs());
        m.wallCost.push_back(t.wallMs() - floor->rounds[r].wallMs());
      }
    }
  }
  return weights;
}

// What the method reports about itself, summed over parts, and the note that explains it.
void addReports(MethodResult& r, const MethodState& m, const Workload& workload,
                const std::vector<std::pair<std::uint32_t, std::uint64_t>>& loads, const RunOptions& options) {
  std::uint32_t slotLimit = 0;
  for (std::size_t p = 0; p < m.morphs.size(); ++p) {
    const sm::MethodReport report = m.morphs[p]->report();
    r.deviceBytes += report.deviceBytes;
    r.hostBytes += report.hostBytes;
    r.boundTargets += static_cast<std::uint32_t>(report.detail("bound targets"));
    r.droppedTargets += report.droppedTargets;
    slotLimit = std::max(slotLimit, report.slotLimit);
    r.bytesPerFrame += report.traffic.bytes(loads[p].second, loads[p].first);
    r.encodings.denseTargets += report.encodings.denseTargets;
    r.encodings.sparseTargets += report.encodings.sparseTargets;
    r.encodings.denseBytes += report.encodings.denseBytes;
    r.encodings.sparseBytes += report.encodings.sparseBytes;
    r.storedDeltas += workload.parts()[p].mesh->totalDeltaCount();
  }
  if (m.morphs.front()->stage() == sm::MorphStage::Nothing) r.note = "the base, unmorphed (error = the whole morph)";
  if (const sm::TargetEncodings& e = r.encodings; e.denseTargets + e.sparseTargets > 0) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "%u targets as dense rows (%.2f MiB), %u as sparse records (%.2f MiB); %.1f B per stored delta",
                  e.denseTargets, double(e.denseBytes) / (1 << 20), e.sparseTargets, double(e.sparseBytes) / (1 << 20),
                  double(e.denseBytes + e.sparseBytes) / double(std::max<std::uint64_t>(r.storedDeltas, 1)));
    r.note = line;
  }
  if (slotLimit == 0) return;  // not an attribute-slot method
  std::uint32_t unbindable = 0;  // parts with more targets than attribute slots
  for (const Part& part : workload.parts()) unbindable += part.mesh->targetCount() > slotLimit;
  if (r.droppedTargets > 0) {
    r.note = "bound the " + std::to_string(r.boundTargets) + " largest-|w| targets, " +
             std::to_string(r.droppedTargets) + " active ones did not fit (error shown is of that subset)";
  } else if (unbindable > 0) {
    r.note = "cannot bind all " + std::to_string(workload.targets()) + " targets (" + std::to_string(slotLimit) +
             " attribute slots on this device); bound the " + std::to_string(r.boundTargets) +
             " active ones instead, largest |w| first";
  } else if (options.binding == sm::AttributeBinding::ActiveTargets) {
    r.note = "bound only the " + std::to_string(r.boundTargets) + " active targets (--dense-binding active)";
  }
  if (options.layout == sm::AttributeLayout::Packed) {
    r.note += std::string(r.note.empty() ? "" : "; ") + "packed layout: one attribute a target (--dense-layout packed)";
  }
}

// The largest error of every part's drawn vertices against the CPU reference, and whether every
// component is within the stated precision.
void addErrors(MethodResult& r, MethodState& m, const Workload& workload,
               const std::vector<std::vector<float>>& weights) {
  bool within = true;
  const auto& parts = workload.parts();
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const sm::ReferencePose ref = sm::evaluateReference(*parts[p].mesh, weights[p]);
    const sm::PrecisionBound bound = sm::precisionBound(*parts[p].mesh, weights[p]);
    const std::vector<sm::MorphVertex> vertices = m.morphs[p]->readBack();
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        const double position = vertices[i].position[c];
        r.maxPositionError = std::max(r.maxPositionError, std::fabs(position - ref.positions[i][c]));
        within = within && sm::withinPrecision(position, ref.positions[i][c], bound.position);
        r.maxNormalError =
            std::max(r.maxNormalError, std::fabs(static_cast<double>(vertices[i].normal[c]) - ref.normals[i][c]));
      }
    }
    r.positionBound = std::max(r.positionBound, bound.position);
  }
  r.withinBound = within;
}

// What auto picks for the workload: the cost model's shortlist tried on the workload's own
// meshes and poses (chooseMethodByTrial), the measured frames' weights cycled through.
sm::MethodChoice autoChoice(const sm::GpuDevice& device, const Workload& workload,
                            const std::vector<const sm::GpuMesh*>& gpuMeshes, const RunOptions& options) {
  const auto& parts = workload.parts();
  const sm::MethodOptions methodOptions = methodOptionsOf(options);
  sm::TrialOptions trial;
  trial.render = options.render;
  const std::uint32_t poses = workload.animated() ? std::min<std::uint32_t>(options.frames, 9) : 1;
  for (std::uint32_t k = 0; k < poses; ++k) {
    trial.poses.push_back(workload.weightsAt(options.warmup + k * std::max<std::uint32_t>(options.frames / poses, 1)));
  }
  // Drawn as the measured frames draw them, in the middle pose's transforms and joints.
  const PartPoses drawn = workload.posesAt(options.warmup + poses / 2 * std::max<std::uint32_t>(options.frames / poses, 1));
  std::vector<sm::MethodSetup> setups;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    setups.push_back({*parts[p].mesh, *gpuMeshes[p], methodOptions, trial.poses[poses / 2][p]});
    sm::DrawItem item{nullptr, drawn.worlds.empty() ? parts[p].world : drawn.worlds[p], parts[p].baseColor,
                      parts[p].texture, parts[p].doubleSided, parts[p].skin};
    if (p < drawn.joints.size()) item.joints = drawn.joints[p];
    trial.items.push_back(item);
  }
  return sm::chooseMethodByTrial(device, *options.costModel, setups, trial);
}

// How the method auto picked compares with the best measured one (methods that left targets out
// drew less and do not count).
void addAutoChoice(WorkloadResult& result, const sm::MethodChoice& choice) {
  result.autoMethod = choice.method;
  result.autoReason = choice.reason;
  const MethodResult* best = nullptr;
  const MethodResult* picked = nullptr;
  for (const MethodResult& r : result.methods) {
    if (r.method == kFloorMethod || !r.skipped.empty() || r.droppedTargets > 0) continue;
    if (!best || r.morphCostMs < best->morphCostMs) best = &r;
    if (r.method == choice.method) picked = &r;
  }
  if (best) result.bestMethod = best->method;
  if (best && picked) {
    // Costs near zero (an idle pose) compare as equal rather than as a ratio of noise.
    const double floorMs = 0.01;
    result.autoVsBest = std::max(picked->morphCostMs, floorMs) / std::max(best->morphCostMs, floorMs);
  }
}


// The method's measured frames summed up: their statistics, its cost against the floor's rounds
// (and every round's, for --compare), and its passes timed back to back.
void addTimings(sm::Context& context, MethodResult& r, const MethodState& m) {
  r.morph = statsOf(m.morph);
  r.draw = statsOf(m.draw);
  r.frame = statsOf(m.frame);
  r.wall = statsOf(m.wall);
  r.firstFrameWallMs = m.firstWall;
  const sm::MorphStage stage = m.morphs.front()->stage();
  r.morphOnHost = stage == sm::MorphStage::Host;
  r.morphCostMs = statsOf(m.cost).median;
  r.wallCostMs = statsOf(m.wallCost).median;
  r.costSamples = m.cost;
  r.wallCostSamples = m.wallCost;
  const double larger = std::max(std::fabs(r.morphCostMs), std::fabs(r.wallCostMs));
  r.costsAgree = larger < 0.05 || std::fabs(r.morphCostMs - r.wallCostMs) <= 0.2 * larger;  // 0.05 ms: noise
  if (stage == sm::MorphStage::Compute) {
    r.morphBatchedMs = batchedMs(
        context, [&](VkCommandBuffer cmd) { sm::MeshRenderer::recordMorphs(cmd, m.items); }, 20, 7);
  }
  if (stage == sm::MorphStage::Host) r.morphBatchedMs = r.morph.median;
}

}  // namespace

WorkloadResult runWorkload(sm::Context& context, const Workload& workload, const RunOptions& options) {
  const sm::GpuDevice& device = context.device();
  const auto started = std::chrono::steady_clock::now();
  const Progress progress = [&](const std::string& what) {
    if (options.progress)
      std::fprintf(stderr, "[morphbench %6.1f s] %s: %s\n", msSince(started) / 1000.0, workload.name().c_str(),
                   what.c_str());
  };
  WorkloadResult result;
  result.name = workload.name();
  result.description = workload.description();
  result.skinned = workload.skinned();
  result.vertices = workload.vertices();
  result.targets = workload.targets();
  // An animated workload's active set changes per frame: its figures are the means over the
  // measured frames (rounded), which is what the throughput divides by.
  {
    const std::uint32_t total = options.warmup + options.frames;
    std::uint64_t targets = 0, deltas = 0;
    for (std::uint32_t f = options.warmup; f < total; ++f) {
      targets += workload.activeTargets(f);
      deltas += workload.activeDeltas(f);
      if (!workload.animated()) break;
    }
    const std::uint64_t n = workload.animated() ? options.frames : 1;
    result.activeTargets = static_cast<std::uint32_t>((targets + n / 2) / n);
    result.activeDeltas = (deltas + n / 2) / n;
  }
  result.density = workload.density();

  progress("uploading");
  // One GpuMesh per mesh (the shared base; the sparse method's evaluator is shared with it):
  // instances of a mesh share it.
  std::map<const sm::MorphMesh*, std::unique_ptr<sm::GpuMesh>> shared;
  std::vector<const sm::GpuMesh*> gpuMeshes;
  for (const Part& part : workload.parts()) {
    auto& g = shared[part.mesh];
    if (!g) g = std::make_unique<sm::GpuMesh>(device, *part.mesh);
    gpuMeshes.push_back(g.get());
  }
  sm::MethodChoice picked;
  if (options.costModel) {
    progress("auto: trying the cost model's shortlist");
    picked = autoChoice(device, workload, gpuMeshes, options);
  }
  std::vector<MethodState> states = createStates(workload, gpuMeshes, options, picked.method, progress);
  const auto weights = measureFrames(device, workload, states, options, progress);

  progress("checking against the CPU reference");
  const auto loads = meanLoads(workload, options);
  for (MethodState& m : states) {
    MethodResult& r = result.methods.emplace_back();
    r.method = m.method;
    r.skipped = m.skipped;
    if (!m.skipped.empty()) continue;
    addTimings(context, r, m);
    addReports(r, m, workload, loads, options);
    addErrors(r, m, workload, weights);
  }
  if (options.costModel) addAutoChoice(result, picked);
  progress("reference copy shader and memcpy");
  result.reference = measureReference(device, result.activeDeltas, 20);
  progress("done");
  return result;
}

}  // namespace morphbench
