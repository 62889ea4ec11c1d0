// The method table: every morph method, by the name the tools share.
#include "sparsemorph/methods/morph_method.h"

#include <string>

#include "sparsemorph/error.h"
#include "sparsemorph/methods/cost_model.h"

namespace sparsemorph {

// One line per method, in the order morphMethods() lists them. Each is defined in its own file,
// engine/src/methods/<name>_method.cpp, as `MethodInfo <name>Method()`.
#define SPARSEMORPH_METHODS(X) \
  X(noneMethod)                \
  X(sparseMethod)              \
  X(sparseVertexMethod)        \
  X(denseComputeMethod)        \
  X(denseAttributeMethod)      \
  X(cpuMethod)

#define SPARSEMORPH_DECLARE_METHOD(factory) MethodInfo factory();
SPARSEMORPH_METHODS(SPARSEMORPH_DECLARE_METHOD)
#undef SPARSEMORPH_DECLARE_METHOD

std::span<const MethodInfo> morphMethods() {
#define SPARSEMORPH_METHOD_ENTRY(factory) factory(),
  static const MethodInfo kMethods[] = {SPARSEMORPH_METHODS(SPARSEMORPH_METHOD_ENTRY)};
#undef SPARSEMORPH_METHOD_ENTRY
  return kMethods;
}

const MethodInfo* findMorphMethod(std::string_view name) {
  for (const MethodInfo& m : morphMethods()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string morphMethodNames(std::string_view separator, bool withAuto) {
  std::string out;
  for (const MethodInfo& m : morphMethods()) {
    if (!out.empty()) out += separator;
    out += m.name;
  }
  if (withAuto) out += std::string(separator) + std::string(kAutoMethod);
  return out;
}

bool isMorphMethodName(std::string_view name) { return name == kAutoMethod || findMorphMethod(name); }

const MethodInfo& morphMethod(std::string_view name) {
  const MethodInfo* info = findMorphMethod(name);
  if (!info) {
    throw Error("unknown morph method '" + std::string(name) + "' (" + morphMethodNames(", ", true) + ")");
  }
  return *info;
}

std::string resolveMorphMethod(std::string_view name, std::span<const MethodSetup> setups) {
  if (name != kAutoMethod) return std::string(morphMethod(name).name);
  const CostModel* model = setups.empty() ? nullptr : setups[0].options.costModel;
  if (!model) {
    throw Error("the method 'auto' chooses by the device's cost model: set MethodOptions::costModel "
                "(loadOrCalibrateCostModel() in sparsemorph/render/cost_calibration.h)");
  }
  std::vector<MeshLoad> loads;
  for (const MethodSetup& s : setups) loads.push_back(meshLoad(s.mesh, s.typicalWeights, s.options.evaluator.weightThreshold));
  // Never a method the device would refuse: a model made elsewhere (or before a feature was
  // turned off) may price one the device lacks features for.
  CostModel usable = *model;
  for (const MethodInfo& m : morphMethods()) {
    if (!missingFeatures(setups[0].gpu.device(), m.needs).empty()) usable.methods.erase(std::string(m.name));
  }
  return chooseMethod(usable, loads, setups[0].options.binding).method;
}

namespace {
const MethodInfo& checkedMethod(std::string_view name, std::span<const MethodSetup> setups) {
  const MethodInfo& info = morphMethod(resolveMorphMethod(name, setups));
  for (const MethodSetup& s : setups) {
    requireFeatures(s.gpu.device(), info.needs, s.gpu.name() + ": the method '" + std::string(info.name) + "'");
  }
  return info;
}
}  // namespace

std::unique_ptr<MeshMorph> createMorph(std::string_view method, const MethodSetup& setup) {
  return checkedMethod(method, {&setup, 1}).create(setup);
}

std::vector<std::unique_ptr<MeshMorph>> createMorphs(std::string_view method, std::span<const MethodSetup> setups) {
  const MethodInfo& info = checkedMethod(method, setups);
  if (info.createGroup && setups.size() > 1) return info.createGroup(setups);
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  for (const MethodSetup& s : setups) morphs.push_back(info.create(s));
  return morphs;
}

}  // namespace sparsemorph
