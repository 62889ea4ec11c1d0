// Measuring the cost model behind `auto` on a device, and its cache (render/cost_calibration.h).
#include "sparsemorph/render/cost_calibration.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "methods/cost_fit.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/procedural_mesh.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/interleaved_rounds.h"
#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/statistics.h"
#include "sparsemorph/vulkan/device_info.h"
#include "util/cache_dir.h"
#include "util/text_format.h"

namespace sparsemorph {
namespace {

// Calibration meshes: small and large, sparse and dense targets, few and many active, so that
// every term of every method is pinned down (see the header's formula).
struct CalibrationCase {
  std::uint32_t vertices;
  double density;
  std::uint32_t active;
};
constexpr CalibrationCase kCases[] = {{3000, 0.05, 2}, {30000, 0.05, 2}, {30000, 0.4, 8}, {3000, 0.4, 8}, {15000, 0.15, 5}};
constexpr std::uint32_t kTargets = 8;
constexpr int kWarmup = 4;
constexpr int kRounds = 21;

// The floor (first) and the candidates this device can run: what a calibration measures.
std::vector<const MethodInfo*> measuredMethods(const GpuDevice& device) {
  std::vector<const MethodInfo*> methods;
  for (const MethodInfo& m : morphMethods()) {
    if (m.cost.role == AutoRole::Excluded || !missingFeatures(device, m.needs).empty()) continue;
    if (m.cost.role == AutoRole::Floor) {
      methods.insert(methods.begin(), &m);
    } else {
      methods.push_back(&m);
    }
  }
  if (methods.empty() || methods[0]->cost.role != AutoRole::Floor) {
    throw Error("calibrating the cost model needs a floor method (AutoRole::Floor) the device can run");
  }
  return methods;
}

// Every measured method with the settings its traits ask to be calibrated with.
MethodOptions calibrationOptions(std::span<const MethodInfo* const> methods) {
  MethodOptions options;
  for (const MethodInfo* m : methods) {
    if (!m->cost.calibrationSettings.empty()) options.settings[std::string(m->name)] = m->cost.calibrationSettings;
  }
  return options;
}

// One calibration mesh: every measured method's median added cost over interleaved rounds.
std::map<std::string, double, std::less<>> measureCase(const GpuDevice& device, OffscreenRenderer& renderer,
                                                       std::span<const MethodInfo* const> methods,
                                                       const CalibrationCase& c, std::uint32_t& slotLimit,
                                                       MeshLoad& load) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = c.vertices, .targets = kTargets, .density = c.density, .seed = 11});
  const std::vector<float> weights = makeRandomWeights(kTargets, c.active, 12);
  load = meshLoad(mesh, weights);
  const GpuMesh gpu(device, mesh);
  const MethodOptions options = calibrationOptions(methods);
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  for (const MethodInfo* m : methods) morphs.push_back(createMorph(m->name, {mesh, gpu, options}));
  const Bounds framing = conservativeBounds(mesh, weights);
  std::vector<RoundCandidate> candidates;
  for (const auto& morph : morphs) candidates.push_back({{morph.get()}, {DrawItem{morph.get()}}});
  const auto samples = measureInterleavedRounds(
      renderer, candidates, framing,
      {.warmup = kWarmup, .rounds = kRounds, .weights = [&](std::uint32_t, std::size_t) { return std::span<const float>(weights); }});
  // By GPU timestamps where the device has them, else by the host's clock.
  const auto frame = [](const RoundSample& s) { return s.timings.gpuTimestamps ? s.frameMs() : s.wallMs(); };
  std::map<std::string, double, std::less<>> cost;
  for (std::size_t m = 1; m < methods.size(); ++m) {
    std::vector<double> added;
    for (int r = 0; r < kRounds; ++r) added.push_back(frame(samples[m].rounds[r]) - frame(samples[0].rounds[r]));
    cost[std::string(methods[m]->name)] = median(added);
  }
  slotLimit = 0;
  for (const auto& morph : morphs) slotLimit = std::max(slotLimit, morph->report().slotLimit);
  return cost;
}

std::string deviceKey(const GpuDevice& device) {
  const VkPhysicalDeviceProperties p = describeDevice(device).properties;
  return std::string(p.deviceName) + " driver " + std::to_string(p.driverVersion) + " id " +
         std::to_string(p.vendorID) + ":" + std::to_string(p.deviceID);
}

}  // namespace

CostModel calibrateCostModel(const GpuDevice& device) {
  RenderSettings settings;
  settings.width = settings.height = 256;
  OffscreenRenderer renderer(device, settings);
  std::vector<const MethodInfo*> methods = measuredMethods(device);
  // A method refused on this device by a limit (sparse-vertex's texel table past
  // maxTexelBufferElements, say) on the largest calibration mesh is left out of the model, so
  // that auto never picks it.
  {
    const MorphMesh largest = makeProceduralMesh({.vertices = 30000, .targets = kTargets, .density = 0.4, .seed = 11});
    const GpuMesh gpu(device, largest);
    std::erase_if(methods, [&](const MethodInfo* m) {
      if (m->cost.role == AutoRole::Floor) return false;
      try {
        (void)createMorph(m->name, {largest, gpu, calibrationOptions(methods)});
        return false;
      } catch (const Error&) {
        return true;
      }
    });
  }
  CostModel model;
  model.device = deviceKey(device);
  std::vector<std::array<double, 4>> rows;
  std::map<std::string, std::vector<double>, std::less<>> y;
  for (const CalibrationCase& c : kCases) {
    MeshLoad load;
    const auto cost = measureCase(device, renderer, methods, c, model.attributeSlots, load);
    rows.push_back({1.0, static_cast<double>(load.activeDeltas), double(load.vertices), 0.0});
    for (const auto& [method, ms] : cost) y[method].push_back(ms);
  }
  for (std::size_t m = 1; m < methods.size(); ++m) {
    const MethodCostTraits& traits = methods[m]->cost;
    std::vector<std::array<double, 4>> r = rows;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const MeshLoad load{std::uint32_t(r[i][2]), kTargets, kCases[i].active, std::uint64_t(r[i][1])};
      const double slots =
          traits.slotsPerVertex ? traits.slotsPerVertex(load, model.attributeSlots, traits.calibrationSettings) : 0.0;
      r[i][3] = r[i][2] * slots;
    }
    const std::string name(methods[m]->name);
    model.methods[name] = fitCostTerms(r, y[name], traits.terms);
  }
  return model;
}

std::filesystem::path costModelCachePath(const GpuDevice& device) {
  return util::cacheDirectory() / util::cacheFileName("cost-model-" + deviceKey(device) + ".txt");
}

CostModel loadOrCalibrateCostModel(const GpuDevice& device, bool* calibrated) {
  const std::filesystem::path path = costModelCachePath(device);
  if (std::ifstream in(path); in) {
    std::stringstream text;
    text << in.rdbuf();
    try {
      CostModel model = parseCostModel(text.str(), path.string());
      // A model from before a method was added lacks it: measured again, so that auto knows it.
      const std::vector<const MethodInfo*> methods = measuredMethods(device);
      const bool complete = std::all_of(methods.begin() + 1, methods.end(),
                                        [&](const MethodInfo* m) { return model.methods.count(m->name) > 0; });
      if (model.device == deviceKey(device) && complete) {
        if (calibrated) *calibrated = false;
        return model;
      }
    } catch (const Error&) {
      // A damaged cache is measured again and rewritten.
    }
  }
  CostModel model = calibrateCostModel(device);
  if (calibrated) *calibrated = true;
  // Written beside and renamed: processes that calibrate at once never read half a file.
  (void)util::writeFileAtomically(path, serializeCostModel(model));
  return model;
}

namespace {

// A trial's inputs per setup and round: the poses cycled through, or the setup's typical weights
// (all ones where it has none, as the prediction assumes); its draw item with `morph` set.
struct TrialInputs {
  const TrialOptions& options;
  std::vector<std::vector<float>> typical;

  TrialInputs(const TrialOptions& o, std::span<const MethodSetup> setups) : options(o) {
    for (const MethodSetup& s : setups) {
      typical.emplace_back(s.typicalWeights.begin(), s.typicalWeights.end());
      if (typical.back().empty()) typical.back().assign(s.mesh.targetCount(), 1.0f);
    }
  }
  const std::vector<float>& weights(int round, std::size_t i) const {
    if (options.poses.empty()) return typical[i];
    const auto& pose = options.poses[std::size_t(round) % options.poses.size()];
    return i < pose.size() ? pose[i] : typical[i];
  }
  DrawItem item(std::size_t i, const MeshMorph* morph) const {
    DrawItem item = i < options.items.size() ? options.items[i] : DrawItem{};
    item.morph = morph;
    return item;
  }
};

// The median of b - a over paired rounds, and its standard error from the median absolute
// deviation (1.2533 x 1.4826 x MAD / sqrt(n): a median's error under normal noise, robust to the
// rounds an interfering wake-up slowed by milliseconds).
struct PairedDifference {
  double median = 0.0;
  double error = 0.0;
};
PairedDifference pairedDifference(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(std::min(a.size(), b.size()));
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = b[i] - a[i];
  const double m = median(d);
  for (double& x : d) x = std::abs(x - m);
  return {m, 1.2533 * 1.4826 * median(d) / std::sqrt(double(std::max<std::size_t>(d.size(), 1)))};
}

struct TrialMeasure {
  std::vector<std::pair<double, std::string>> ranked;  // cheapest first: median of (frame - the floor's frame)
  PairedDifference gap;  // the second cheapest's frames less the cheapest's, round by round
  bool apart = true;     // that gap above options.apartErrors of its error
  bool settled = true;   // apart, and none measured below the floor: more rounds would not change the pick
  int rounds = 0;
};

// Interleaved rounds of `names` (the floor first) on the setups, in a fresh seeded order each
// round, until `options.rounds` (`maxRounds` while the two cheapest are not told apart), or past
// the budget once `minRounds` are done.
TrialMeasure measureTrial(const GpuDevice& device, std::span<const MethodSetup> setups, const std::vector<std::string>& names,
                          const TrialOptions& options) {
  const TrialInputs in(options, setups);
  Bounds framing;
  for (std::size_t i = 0; i < setups.size(); ++i) {
    framing.add(conservativeBounds(setups[i].mesh, in.weights(0, i)).transformed(in.item(i, nullptr).model));
  }
  OffscreenRenderer renderer(device, options.render);
  std::vector<std::vector<std::unique_ptr<MeshMorph>>> morphs;
  std::vector<RoundCandidate> candidates;
  // The model prices methods, not meshes: a candidate the device refuses for these meshes (a
  // limit, named in the Error) is left out of the trial; the floor is never refused.
  std::vector<std::string> kept;
  for (const std::string& name : names) {
    std::vector<std::unique_ptr<MeshMorph>> made;
    try {
      made = createMorphs(name, setups);
    } catch (const Error&) {
      if (kept.empty()) throw;
      continue;
    }
    kept.push_back(name);
    RoundCandidate& c = candidates.emplace_back();
    for (auto& morph : morphs.emplace_back(std::move(made))) c.morphs.push_back(morph.get());
    for (std::size_t i = 0; i < c.morphs.size(); ++i) c.items.push_back(in.item(i, c.morphs[i]));
  }
  // Each candidate's frames by the host's clock (setting the weights, recording, submitting,
  // waiting), which holds wherever the morph runs.
  const auto frames = [](const CandidateSamples& c) {
    std::vector<double> ms;
    for (const RoundSample& s : c.rounds) ms.push_back(s.wallMs());
    return ms;
  };
  const auto ranked = [&](std::span<const CandidateSamples> samples) {
    std::vector<std::pair<double, std::string>> measured;
    const std::vector<double> floor = frames(samples[0]);
    for (std::size_t k = 1; k < samples.size(); ++k) {
      const std::vector<double> mine = frames(samples[k]);
      std::vector<double> added;
      for (std::size_t r = 0; r < mine.size(); ++r) added.push_back(mine[r] - floor[r]);
      measured.emplace_back(median(added), kept[k]);
    }
    std::stable_sort(measured.begin(), measured.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    return measured;
  };
  // Told apart: the two cheapest's paired gap above apartErrors of its error. Settled: apart, and
  // none cheaper than the floor, which costs nothing (a median below it: the rounds' noise still
  // larger than what they measure; seen on lavapipe: the bundled head's sparse at -0.2 ms after 41
  // rounds). Unsettled, the trial goes on; a gap told apart still decides without the model (seen
  // on a loaded CI machine: cpu at -0.67 ms, 68 ms below the second).
  const auto measure = [&](std::span<const CandidateSamples> samples) {
    TrialMeasure t{ranked(samples), {}, true, true, int(samples[0].rounds.size())};
    if (t.ranked.size() < 2) return t;
    const auto framesOf = [&](const std::string& name) {
      return frames(samples[std::size_t(std::find(kept.begin(), kept.end(), name) - kept.begin())]);
    };
    t.gap = pairedDifference(framesOf(t.ranked[0].second), framesOf(t.ranked[1].second));
    t.apart = t.gap.median > options.apartErrors * t.gap.error;
    t.settled = t.apart && t.ranked[0].first >= -0.02;
    return t;
  };
  const auto started = std::chrono::steady_clock::now();
  const auto samples = measureInterleavedRounds(
      renderer, candidates, framing,
      {.warmup = std::uint32_t(options.warmup),
       .rounds = std::uint32_t(std::max(options.rounds, options.maxRounds)),
       .weights = [&](std::uint32_t round, std::size_t i) { return std::span<const float>(in.weights(int(round), i)); },
       .done = [&](std::span<const CandidateSamples> soFar) {
         const int rounds = int(soFar[0].rounds.size());
         const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
         if (rounds >= options.minRounds && spent > options.budgetSeconds) return true;
         return rounds >= options.rounds && measure(soFar).settled;
       }});
  return measure(samples);
}

}  // namespace

MethodChoice chooseMethodByTrial(const GpuDevice& device, const CostModel& model, std::span<const MethodSetup> setups,
                                 const TrialOptions& options) {
  if (setups.empty()) throw Error("choosing a method by trial: no meshes");
  std::vector<MeshLoad> loads;
  for (const MethodSetup& s : setups) loads.push_back(meshLoad(s.mesh, s.typicalWeights));
  MethodChoice predicted = chooseMethod(model, loads, setups[0].options.settings);
  if (std::all_of(loads.begin(), loads.end(), [](const MeshLoad& l) { return l.activeTargets == 0; })) return predicted;
  const double best = predicted.ranked[0].second;
  // The floor first: each round's cost of a candidate is its frame minus the floor's frame of the
  // same round, which cancels what the whole machine did meanwhile (as morphbench measures).
  const MethodInfo* floor = nullptr;
  for (const MethodInfo& m : morphMethods()) {
    if (m.cost.role == AutoRole::Floor && !floor) floor = &m;
  }
  if (!floor) throw Error("choosing a method by trial needs a floor method (AutoRole::Floor)");
  std::vector<std::string> names = {std::string(floor->name)};
  for (const auto& [name, ms] : predicted.ranked) {
    if (names.size() <= options.maxCandidates && ms <= options.shortlistRatio * best) names.push_back(name);
  }
  if (names.size() < 3) return predicted;  // the floor and one candidate: nothing to choose

  const TrialMeasure trial = measureTrial(device, setups, names, options);
  const auto& measured = trial.ranked;
  const auto predictedMs = [&](const std::string& method) {
    for (const auto& [name, ms] : predicted.ranked) {
      if (name == method) return ms;
    }
    return 0.0;
  };
  MethodChoice choice = predicted;
  choice.method = measured[0].second;
  // Not told apart within the budget: of those two, the one the model predicts cheaper.
  if (!trial.apart && predictedMs(measured[1].second) < predictedMs(measured[0].second)) choice.method = measured[1].second;
  choice.predictedMs = predictedMs(choice.method);
  choice.reason = measured[0].second + util::formatNumbers(": measured %.3f ms", measured[0].first);
  for (std::size_t i = 1; i < measured.size(); ++i) {
    choice.reason += (i == 1 ? "; " : ", ") + measured[i].second + util::formatNumbers(" %.3f", measured[i].first);
  }
  if (!trial.apart) {
    choice.reason = choice.method + ", the two cheapest not told apart (" +
                    util::formatNumbers("%.3f +- %.3f ms", trial.gap.median, trial.gap.error) +
                    " between them), the one predicted cheaper; " + choice.reason;
  }
  choice.reason += " (trial: medians over " + std::to_string(trial.rounds) + " interleaved rounds at " +
                   std::to_string(options.render.width) + "x" + std::to_string(options.render.height) +
                   " of each frame less " + std::string(floor->name) + "'s, the " + std::to_string(measured.size()) +
                   " methods predicted within " + util::formatNumbers("%.1fx", options.shortlistRatio) +
                   " of the cheapest); predicted " + predicted.reason;
  return choice;
}

}  // namespace sparsemorph
