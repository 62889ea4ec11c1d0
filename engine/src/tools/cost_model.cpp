// The per-device cost model behind `auto` (tools/cost_model.h): calibration frames, the fit,
// the cache file and the choice.
#include "sparsemorph/tools/cost_model.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include "sparsemorph/error.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/tools/procedural_mesh.h"
#include "util/text_format.h"

namespace sparsemorph {
namespace {

// The methods auto chooses from (none is the floor, not a choice).
constexpr std::array<std::string_view, 4> kChoices = {"sparse", "dense-compute", "dense-attribute", "cpu"};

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

double slotsOf(std::string_view method, const MeshLoad& m, std::uint32_t slotLimit, AttributeBinding binding) {
  if (method == "dense-compute") return m.activeTargets;
  if (method != "dense-attribute") return 0.0;
  const bool all = binding == AttributeBinding::AllTargets && m.targets <= slotLimit;
  return all ? m.targets : std::min(m.activeTargets, slotLimit);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// One calibration mesh: every method's median added cost over interleaved rounds.
std::map<std::string, double, std::less<>> measureCase(const GpuDevice& device, OffscreenRenderer& renderer,
                                                       const CalibrationCase& c, std::uint32_t& slotLimit,
                                                       MeshLoad& load) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = c.vertices, .targets = kTargets, .density = c.density, .seed = 11});
  const std::vector<float> weights = makeRandomWeights(kTargets, c.active, 12);
  load = meshLoad(mesh, weights);
  const MorphEvaluator evaluator(device, mesh);
  const MethodOptions options{true, AttributeBinding::ActiveTargets, 0};
  std::vector<std::string> names = {"none"};
  names.insert(names.end(), kChoices.begin(), kChoices.end());
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  for (const std::string& n : names) morphs.push_back(createMorph(n, {device, mesh, evaluator, options}));
  const Bounds framing = conservativeBounds(mesh, weights);
  std::vector<std::vector<double>> frames(names.size());
  for (int round = 0; round < kWarmup + kRounds; ++round) {
    for (std::size_t m = 0; m < morphs.size(); ++m) {
      const auto start = std::chrono::steady_clock::now();
      morphs[m]->setWeights(weights);
      const double hostMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const DrawItem item{morphs[m].get()};
      const FrameTimings t = renderer.drawFrame(std::span<const DrawItem>(&item, 1), framing);
      const double morphMs = morphs[m]->stage() == MorphStage::Host ? hostMs : t.morphMs;
      if (round >= kWarmup) frames[m].push_back(t.gpuTimestamps ? morphMs + t.drawMs : t.wallMs + hostMs);
    }
  }
  std::map<std::string, double, std::less<>> cost;
  for (std::size_t m = 1; m < names.size(); ++m) {
    std::vector<double> added;
    for (int r = 0; r < kRounds; ++r) added.push_back(frames[m][r] - frames[0][r]);
    cost[names[m]] = median(added);
  }
  slotLimit = morphs[3]->report().slotLimit;
  return cost;
}

std::string deviceKey(const GpuDevice& device) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(device.physicalDevice, &p);
  return std::string(p.deviceName) + " driver " + std::to_string(p.driverVersion) + " id " +
         std::to_string(p.vendorID) + ":" + std::to_string(p.deviceID);
}

}  // namespace

MeshLoad meshLoad(const MorphMesh& mesh, std::span<const float> weights, float threshold) {
  MeshLoad load{mesh.vertexCount(), mesh.targetCount(), 0, 0};
  for (std::size_t t = 0; t < mesh.targets.size() && t < weights.size(); ++t) {
    if (std::isfinite(weights[t]) && std::fabs(weights[t]) > threshold && !mesh.targets[t].deltas.empty()) {
      ++load.activeTargets;
      load.activeDeltas += mesh.targets[t].deltas.size();
    }
  }
  return load;
}

std::vector<MeshLoad> assetLoads(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights) {
  std::vector<MeshLoad> loads;
  for (const AssetNode& node : drawnNodes(asset)) {
    for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
      loads.push_back(meshLoad(prim.geometry, meshWeights.at(node.mesh)));
    }
  }
  return loads;
}

double predictCostMs(const CostModel& model, std::string_view method, std::span<const MeshLoad> meshes,
                     AttributeBinding binding) {
  const auto it = model.methods.find(method);
  if (it == model.methods.end()) return std::numeric_limits<double>::infinity();
  const MethodCostTerms& k = it->second;
  double ms = 0.0;
  for (const MeshLoad& m : meshes) {
    if (m.activeTargets == 0 && method == "sparse") continue;  // an idle sparse morph records nothing
    ms += k.fixedMs + k.perDeltaMs * static_cast<double>(m.activeDeltas) + k.perVertexMs * m.vertices +
          k.perVertexSlotMs * m.vertices * slotsOf(method, m, model.attributeSlots, binding);
  }
  return ms;
}

MethodChoice chooseMethod(const CostModel& model, std::span<const MeshLoad> meshes, AttributeBinding binding) {
  std::vector<std::pair<double, std::string>> ranked;
  for (std::string_view m : kChoices) ranked.emplace_back(predictCostMs(model, m, meshes, binding), std::string(m));
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  MethodChoice choice{ranked[0].second, ranked[0].first, {}};
  choice.reason = ranked[0].second + util::formatNumbers(": predicted %.3f ms", ranked[0].first);
  for (std::size_t i = 1; i < ranked.size(); ++i) {
    choice.reason += (i == 1 ? "; " : ", ") + ranked[i].second + util::formatNumbers(" %.3f", ranked[i].first);
  }
  choice.reason += " (cost model of " + model.device + ")";
  return choice;
}

// Least squares for y = X b (columns: 1, deltas, vertices, vertices x slots), by the normal
// equations with the columns a method does not use left out. Negative terms are refitted as zero.
MethodCostTerms fitCostTerms(const std::vector<std::array<double, 4>>& rows, const std::vector<double>& y,
                             std::array<bool, 4> use) {
  for (int pass = 0; pass < 4; ++pass) {
    double a[4][5] = {};
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) a[i][j] += use[i] && use[j] ? rows[r][i] * rows[r][j] : 0.0;
        a[i][4] += use[i] ? rows[r][i] * y[r] : 0.0;
      }
    }
    for (int i = 0; i < 4; ++i) {
      if (!use[i]) a[i][i] = 1.0;  // a fixed zero
    }
    for (int c = 0; c < 4; ++c) {  // Gauss-Jordan with partial pivoting
      int pivot = c;
      for (int r = c + 1; r < 4; ++r) {
        if (std::fabs(a[r][c]) > std::fabs(a[pivot][c])) pivot = r;
      }
      std::swap(a[c], a[pivot]);
      if (std::fabs(a[c][c]) < 1e-300) continue;
      for (int r = 0; r < 4; ++r) {
        if (r == c) continue;
        const double f = a[r][c] / a[c][c];
        for (int k = c; k < 5; ++k) a[r][k] -= f * a[c][k];
      }
    }
    double b[4];
    bool negative = false;
    for (int i = 0; i < 4; ++i) {
      b[i] = use[i] && std::fabs(a[i][i]) > 1e-300 ? a[i][4] / a[i][i] : 0.0;
      if (b[i] < 0.0) {
        use[i] = false;
        negative = true;
      }
    }
    if (!negative || pass == 3) return {std::max(b[0], 0.0), std::max(b[1], 0.0), std::max(b[2], 0.0), std::max(b[3], 0.0)};
  }
  return {};
}

CostModel calibrateCostModel(const GpuDevice& device) {
  RenderSettings settings;
  settings.width = settings.height = 256;
  OffscreenRenderer renderer(device, settings);
  CostModel model;
  model.device = deviceKey(device);
  std::vector<std::array<double, 4>> rows;
  std::map<std::string, std::vector<double>, std::less<>> y;
  for (const CalibrationCase& c : kCases) {
    MeshLoad load;
    const auto cost = measureCase(device, renderer, c, model.attributeSlots, load);
    rows.push_back({1.0, static_cast<double>(load.activeDeltas), double(load.vertices), 0.0});
    for (const auto& [method, ms] : cost) y[method].push_back(ms);
  }
  for (std::string_view method : kChoices) {
    std::vector<std::array<double, 4>> r = rows;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const MeshLoad load{std::uint32_t(r[i][2]), kTargets, kCases[i].active, std::uint64_t(r[i][1])};
      r[i][3] = r[i][2] * slotsOf(method, load, model.attributeSlots, AttributeBinding::ActiveTargets);
    }
    const bool dense = method == "dense-compute" || method == "dense-attribute";
    model.methods[std::string(method)] = fitCostTerms(r, y[std::string(method)], {true, !dense, true, dense});
  }
  return model;
}

std::string serializeCostModel(const CostModel& model) {
  std::ostringstream s;
  s.precision(9);
  s << "sparsemorph cost model 1\ndevice " << model.device << "\nslots " << model.attributeSlots << "\n";
  for (const auto& [name, k] : model.methods) {
    s << "method " << name << ' ' << k.fixedMs << ' ' << k.perDeltaMs << ' ' << k.perVertexMs << ' ' << k.perVertexSlotMs
      << "\n";
  }
  return s.str();
}

CostModel parseCostModel(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  CostModel model;
  if (!std::getline(in, line) || line != "sparsemorph cost model 1") throw Error(source + ": not a cost model (version 1)");
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "device") {
      model.device = line.size() > 7 ? line.substr(7) : "";
    } else if (key == "slots") {
      l >> model.attributeSlots;
    } else if (key == "method") {
      std::string name;
      MethodCostTerms k;
      l >> name >> k.fixedMs >> k.perDeltaMs >> k.perVertexMs >> k.perVertexSlotMs;
      if (l.fail() || !std::isfinite(k.fixedMs + k.perDeltaMs + k.perVertexMs + k.perVertexSlotMs)) {
        throw Error(source + ": malformed line '" + line + "'");
      }
      model.methods[name] = k;
    } else if (!key.empty()) {
      throw Error(source + ": unknown line '" + line + "'");
    }
  }
  if (model.methods.empty()) throw Error(source + ": no methods");
  return model;
}

std::filesystem::path costModelCachePath(const GpuDevice& device) {
  std::filesystem::path dir;
  if (const char* d = std::getenv("SPARSEMORPH_CACHE_DIR"); d && *d) {
    dir = d;
  } else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    dir = std::filesystem::path(x) / "sparsemorph";
  } else {
    const char* home = std::getenv("HOME");
    dir = std::filesystem::path(home && *home ? home : "/tmp") / ".cache" / "sparsemorph";
  }
  std::string name = "cost-model-" + deviceKey(device) + ".txt";
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  }
  return dir / name;
}

CostModel loadOrCalibrateCostModel(const GpuDevice& device, bool* calibrated) {
  const std::filesystem::path path = costModelCachePath(device);
  if (std::ifstream in(path); in) {
    std::stringstream text;
    text << in.rdbuf();
    try {
      CostModel model = parseCostModel(text.str(), path.string());
      if (model.device == deviceKey(device)) {
        if (calibrated) *calibrated = false;
        return model;
      }
    } catch (const Error&) {
      // A damaged cache is measured again and rewritten.
    }
  }
  CostModel model = calibrateCostModel(device);
  if (calibrated) *calibrated = true;
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  // Written beside and renamed: processes that calibrate at once never read half a file.
  const std::filesystem::path temp = path.string() + "." + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  if (std::ofstream out(temp); out && (out << serializeCostModel(model))) {
    out.close();
    std::filesystem::rename(temp, path, ec);
  }
  std::filesystem::remove(temp, ec);
  return model;
}

}  // namespace sparsemorph
