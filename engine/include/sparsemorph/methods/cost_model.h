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
// where slots are the targets the method reads per vertex and the terms it has are its own
// (MethodInfo::cost, method_traits.h: the dense methods' slots are their active or bound targets).
// This file is the model's data and its choice; render/cost_calibration.h measures it.
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "sparsemorph/methods/method_traits.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

struct MethodCostTerms {
  double fixedMs = 0.0;
  double perDeltaMs = 0.0;
  double perVertexMs = 0.0;
  double perVertexSlotMs = 0.0;
};

struct CostModel {
  std::string device;               // name and driver version: what the cache is keyed on
  std::uint32_t attributeSlots = 0;  // the device's vertex-attribute slots for morph targets (slotsPerVertex)
  std::map<std::string, MethodCostTerms, std::less<>> methods;  // the candidates auto chooses from
};

// The predicted cost of `method` for these meshes (ms); +infinity for a method the model lacks.
// `settings`: each method's own (MethodOptions::settings), which its slotsPerVertex reads.
double predictCostMs(const CostModel& model, std::string_view method, std::span<const MeshLoad> meshes,
                     const std::map<std::string, MethodSettings, std::less<>>& settings = {});

struct MethodChoice {
  std::string method;
  double predictedMs = 0.0;
  std::string reason;  // "sparse: predicted 0.31 ms; dense-attribute 0.52, cpu 0.90, ... (cost model of <device>)"
  std::vector<std::pair<std::string, double>> ranked;  // every candidate's prediction, cheapest first
};
// The candidate (MethodCostTraits::role) with the lowest predicted cost for these meshes together
// (one method per scene), of those the model has.
MethodChoice chooseMethod(const CostModel& model, std::span<const MeshLoad> meshes,
                          const std::map<std::string, MethodSettings, std::less<>>& settings = {});

// Text form of the cache file, and back (throws Error naming `source` on a malformed file).
std::string serializeCostModel(const CostModel& model);
CostModel parseCostModel(const std::string& text, const std::string& source);

}  // namespace sparsemorph
