// The method table: every morph method, by the name the tools share.
#include "sparsemorph/methods/morph_method.h"

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include "sparsemorph/error.h"
#include "sparsemorph/methods/cost_model.h"
#include "sparsemorph/vulkan/device_info.h"
#include "util/text_format.h"

namespace sparsemorph {

// One line per built-in method, in the order morphMethods() lists them. Each is defined in its own
// folder, engine/src/methods/<name>/<name>_method.cpp, as `MethodInfo <name>Method()`. Methods
// from outside the library come after them (registerMorphMethod).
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

namespace {

// The built-in methods, then the registered ones. Room for kMaxMethods is reserved up front, so
// that the spans and pointers handed out stay valid as methods are registered.
constexpr std::size_t kMaxMethods = 64;
struct MethodTable {
  std::vector<MethodInfo> methods;
  std::deque<std::string> names;  // the registered methods' names and summaries, kept here
  MethodTable() {
    methods.reserve(kMaxMethods);
#define SPARSEMORPH_METHOD_ENTRY(factory) methods.push_back(factory());
    SPARSEMORPH_METHODS(SPARSEMORPH_METHOD_ENTRY)
#undef SPARSEMORPH_METHOD_ENTRY
  }
};
MethodTable& table() {
  static MethodTable t;
  return t;
}

}  // namespace

std::span<const MethodInfo> morphMethods() { return table().methods; }

void registerMorphMethod(const MethodInfo& method) {
  MethodTable& t = table();
  const std::string name(method.name);
  if (name.empty() || name == kAutoMethod || name == kDefaultMethod || name.find_first_of(" ,:=") != std::string::npos) {
    throw Error("registerMorphMethod: '" + name + "' cannot name a method (empty, 'auto', or with a space, ',', ':' or '=')");
  }
  if (findMorphMethod(name)) throw Error("registerMorphMethod: a method named '" + name + "' exists already");
  if (!method.create) throw Error("registerMorphMethod: the method '" + name + "' has no create function");
  if (t.methods.size() == kMaxMethods) {
    throw Error("registerMorphMethod: the table holds " + std::to_string(kMaxMethods) + " methods, '" + name + "' is one too many");
  }
  MethodInfo kept = method;
  kept.name = t.names.emplace_back(name);
  kept.summary = t.names.emplace_back(method.summary);
  t.methods.push_back(kept);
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
  if (withAuto) out += std::string(separator) + std::string(kDefaultMethod) + std::string(separator) + std::string(kAutoMethod);
  return out;
}

MethodSpec parseMethodSpec(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  MethodSpec out{std::string(spec.substr(0, colon)), {}};
  const auto bad = [&](const std::string& why) {
    return Error("method '" + std::string(spec) + "': " + why + " (name:key=value,key=value)");
  };
  if (out.name.empty()) throw bad("no method name");
  if (colon == std::string_view::npos) return out;
  std::string_view rest = spec.substr(colon + 1);
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view part = rest.substr(0, comma);
    const std::size_t eq = part.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == part.size()) {
      throw bad("'" + std::string(part) + "' is not key=value");
    }
    out.settings[std::string(part.substr(0, eq))] = std::string(part.substr(eq + 1));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return out;
}

std::string_view settingOr(const MethodSettings& settings, std::string_view key, std::string_view fallback) {
  const auto it = settings.find(key);
  return it == settings.end() ? fallback : std::string_view(it->second);
}

std::size_t settingChoice(const MethodSettings& settings, std::string_view method, std::string_view key,
                          std::span<const std::string_view> choices, std::size_t fallback) {
  const auto it = settings.find(key);
  if (it == settings.end()) return fallback;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == it->second) return i;
  }
  std::string list;
  for (const std::string_view c : choices) {
    if (!list.empty()) list += '|';
    list += c;
  }
  throw Error("the method '" + std::string(method) + "': " + std::string(key) + " takes " + list + ", not '" + it->second + "'");
}

double settingNumber(const MethodSettings& settings, std::string_view method, std::string_view key, double fallback,
                     double min, double max) {
  const auto it = settings.find(key);
  if (it == settings.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !(v >= min && v <= max)) {
    throw Error("the method '" + std::string(method) + "': " + std::string(key) + " takes a number from " +
                util::formatNumbers("%g to %g", min, max) + ", not '" + it->second + "'");
  }
  return v;
}

bool isMorphMethodName(std::string_view name) {
  const std::string_view bare = name.substr(0, name.find(':'));
  return bare == kAutoMethod || bare == kDefaultMethod || findMorphMethod(bare);
}

const MethodInfo& morphMethod(std::string_view name) {
  const MethodInfo* info = findMorphMethod(name);
  if (!info) {
    throw Error("unknown morph method '" + std::string(name) + "' (" + morphMethodNames(", ", true) + ")");
  }
  return *info;
}

std::string resolveMorphMethod(std::string_view spec, std::span<const MethodSetup> setups) {
  const std::string name = parseMethodSpec(spec).name;
  if (name != kAutoMethod) return std::string(morphMethod(name).name);
  const CostModel* model = setups.empty() ? nullptr : setups[0].options.costModel;
  if (!model) {
    throw Error("the method 'auto' chooses by the device's cost model: set MethodOptions::costModel "
                "(loadOrCalibrateCostModel() in sparsemorph/render/cost_calibration.h)");
  }
  std::vector<MeshLoad> loads;
  for (const MethodSetup& s : setups) loads.push_back(meshLoad(s.mesh, s.typicalWeights));
  // Never a method the device would refuse: a model made elsewhere (or before a feature was
  // turned off) may price one the device lacks features for.
  CostModel usable = *model;
  for (const MethodInfo& m : morphMethods()) {
    const std::uint32_t stage = describeDevice(setups[0].gpu.device()).properties.limits.maxPerStageDescriptorStorageBuffers;
    if (!missingFeatures(setups[0].gpu.device(), m.needs).empty() || m.storageBuffersPerStage > stage) {
      usable.methods.erase(std::string(m.name));
    }
  }
  return chooseMethod(usable, loads, setups[0].options.settings).method;
}

namespace {

// The settings `info` takes, listed for messages: "binding=all|active, layout=classic|packed".
std::string settingList(const MethodInfo& info) {
  std::string out;
  for (const MethodSetting& k : info.settings) out += (out.empty() ? "" : ", ") + std::string(k.key) + "=" + std::string(k.values);
  return out.empty() ? "no settings" : out;
}

// The method `spec` names (auto resolved), its features checked on every setup's device, and the
// setups with its settings: the options' for it under the spec's, every key one it takes.
const MethodInfo& checkedMethod(std::string_view spec, std::span<const MethodSetup> setups, MethodSettings& settings) {
  const MethodSpec parsed = parseMethodSpec(spec);
  const MethodInfo& info = morphMethod(resolveMorphMethod(spec, setups));
  for (const MethodSetup& s : setups) {
    requireFeatures(s.gpu.device(), info.needs, s.gpu.name() + ": the method '" + std::string(info.name) + "'");
  }
  if (!setups.empty()) {
    const auto given = setups[0].options.settings.find(info.name);
    if (given != setups[0].options.settings.end()) settings = given->second;
  }
  for (const auto& [key, value] : parsed.settings) settings[key] = value;
  for (const auto& entry : settings) {
    const std::string& key = entry.first;  // a name, not a structured binding: clang 14 captures none
    const bool known = std::any_of(info.settings.begin(), info.settings.end(), [&](const MethodSetting& k) { return k.key == key; });
    if (!known) {
      throw Error("the method '" + std::string(info.name) + "' takes no setting '" + key + "' (it takes " + settingList(info) + ")");
    }
  }
  return info;
}

// The setups with the method's settings in place of what the options had for it.
std::vector<MethodSetup> withSettings(std::span<const MethodSetup> setups, std::string_view method,
                                      const MethodSettings& settings) {
  std::vector<MethodSetup> out(setups.begin(), setups.end());
  for (MethodSetup& s : out) s.options.settings[std::string(method)] = settings;
  return out;
}

}  // namespace

std::unique_ptr<MeshMorph> createMorph(std::string_view method, const MethodSetup& setup) {
  if (parseMethodSpec(method).name == kDefaultMethod) return std::move(createDefaultMorphs({&setup, 1}).at(0));
  MethodSettings settings;
  const MethodInfo& info = checkedMethod(method, {&setup, 1}, settings);
  return info.create(withSettings({&setup, 1}, info.name, settings)[0]);
}

std::vector<std::unique_ptr<MeshMorph>> createDefaultMorphs(std::span<const MethodSetup> setups,
                                                            std::vector<std::string>* refused) {
  std::vector<std::string> why;
  for (const std::string_view candidate : kDefaultCandidates) {
    try {
      std::vector<std::unique_ptr<MeshMorph>> morphs = createMorphs(candidate, setups);
      if (refused) *refused = why;
      return morphs;
    } catch (const Error& e) {  // a refusal by feature or limit, named; the next candidate may run
      why.push_back(std::string(candidate) + ": " + e.what());
    }
  }
  std::string all;
  for (const std::string& w : why) all += (all.empty() ? "" : "; ") + w;
  throw Error("no method runs here: " + all);
}

std::vector<std::unique_ptr<MeshMorph>> createMorphs(std::string_view method, std::span<const MethodSetup> setups) {
  if (parseMethodSpec(method).name == kDefaultMethod) return createDefaultMorphs(setups);
  MethodSettings settings;
  const MethodInfo& info = checkedMethod(method, setups, settings);
  const std::vector<MethodSetup> mine = withSettings(setups, info.name, settings);
  if (info.createGroup && mine.size() > 1) return info.createGroup(mine);
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  for (const MethodSetup& s : mine) morphs.push_back(info.create(s));
  return morphs;
}

const MethodSettings& MethodSetup::settings(std::string_view method) const {
  static const MethodSettings kNone;
  const auto it = options.settings.find(method);
  return it == options.settings.end() ? kNone : it->second;
}

}  // namespace sparsemorph
