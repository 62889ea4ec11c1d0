#pragma once
// `auto`: picks the cheapest morph method for a mesh on a device, from a measured cost model.
//
// What each method adds to a frame depends on the device far more than on theory (lavapipe runs
// a storage-buffer access at tens of cycles and a vertex attribute at a few; a GPU the other way
// round), so the model is fitted per device from frames it measures: a few procedural meshes,
// every method, interleaved rounds. Calibrating takes a few seconds; the model is cached per
// device and driver (costModelCachePath()) and reused by every tool.
//
// Per method, the predicted cost of one mesh (ms) is
//   fixed + perDelta * activeDeltas + perVertex * vertices + perVertexSlot * vertices * slots
// where slots are the dense method's targets per vertex: the active ones for dense-compute, the
// bound ones for dense-attribute (all targets when they fit its attribute slots, else the active).
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "sparsemorph/assets/morph_asset.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

struct MethodCostTerms {
  double fixedMs = 0.0;
  double perDeltaMs = 0.0;
  double perVertexMs = 0.0;
  double perVertexSlotMs = 0.0;
};

struct CostModel {
  std::string device;               // name and driver version: what the cache is keyed on
  std::uint32_t attributeSlots = 0;  // dense-attribute's slot limit on this device
  std::map<std::string, MethodCostTerms, std::less<>> methods;  // the methods auto chooses from
};

// One mesh's load for a pose: what the terms multiply.
struct MeshLoad {
  std::uint32_t vertices = 0;
  std::uint32_t targets = 0;
  std::uint32_t activeTargets = 0;  // |w| > threshold with at least one delta
  std::uint64_t activeDeltas = 0;
};
MeshLoad meshLoad(const MorphMesh& mesh, std::span<const float> weights, float threshold = 0.0f);
// One load per drawn (node, primitive) of an asset posed with resolveMeshWeights()' weights.
std::vector<MeshLoad> assetLoads(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights);

// The predicted cost of `method` for these meshes (ms); +infinity for a method the model lacks.
double predictCostMs(const CostModel& model, std::string_view method, std::span<const MeshLoad> meshes,
                     AttributeBinding binding = AttributeBinding::AllTargets);

struct MethodChoice {
  std::string method;
  double predictedMs = 0.0;
  std::string reason;  // "sparse: predicted 0.31 ms; dense-attribute 0.52, cpu 0.90, ... (cost model of <device>)"
};
// The method with the lowest predicted cost for these meshes together (one method per scene).
MethodChoice chooseMethod(const CostModel& model, std::span<const MeshLoad> meshes,
                          AttributeBinding binding = AttributeBinding::AllTargets);

// Least-squares fit of one method's terms to measured costs: rows are (1, deltas, vertices,
// vertices x slots) per sample, `use` says which terms the method has. No term comes out
// negative (a negative one is refitted as zero). Exposed for tests; calibrateCostModel() uses it.
MethodCostTerms fitCostTerms(const std::vector<std::array<double, 4>>& rows, const std::vector<double>& costMs,
                             std::array<bool, 4> use);

// Measures the calibration workloads on `device` (blocking, a few seconds on lavapipe).
CostModel calibrateCostModel(const GpuDevice& device);

// $SPARSEMORPH_CACHE_DIR, else $XDG_CACHE_HOME/sparsemorph, else $HOME/.cache/sparsemorph, plus
// a file name made from the device and driver.
std::filesystem::path costModelCachePath(const GpuDevice& device);
// The cached model of this device, or a fresh calibration written to the cache (a cache that
// cannot be written is not an error: the model is then measured again next time). `calibrated`
// says which it was.
CostModel loadOrCalibrateCostModel(const GpuDevice& device, bool* calibrated = nullptr);

// Text form of the cache file, and back (throws Error naming `source` on a malformed file).
std::string serializeCostModel(const CostModel& model);
CostModel parseCostModel(const std::string& text, const std::string& source);

}  // namespace sparsemorph
