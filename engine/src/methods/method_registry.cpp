// The method table: every morph method, by the name the tools share.
#include "sparsemorph/methods/morph_method.h"

#include <string>

#include "sparsemorph/error.h"

namespace sparsemorph {

// One line per method, in the order morphMethods() lists them. Each is defined in its own file,
// engine/src/methods/<name>_method.cpp, as `MethodInfo <name>Method()`.
#define SPARSEMORPH_METHODS(X) \
  X(noneMethod)                \
  X(sparseMethod)              \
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

std::string morphMethodNames(std::string_view separator) {
  std::string out;
  for (const MethodInfo& m : morphMethods()) {
    if (!out.empty()) out += separator;
    out += m.name;
  }
  return out;
}

const MethodInfo& morphMethod(std::string_view name) {
  const MethodInfo* info = findMorphMethod(name);
  if (!info) throw Error("unknown morph method '" + std::string(name) + "' (" + morphMethodNames() + ")");
  return *info;
}

std::unique_ptr<MeshMorph> createMorph(std::string_view method, const MethodSetup& setup) {
  return morphMethod(method).create(setup);
}

std::vector<std::unique_ptr<MeshMorph>> createMorphs(std::string_view method, std::span<const MethodSetup> setups) {
  const MethodInfo& info = morphMethod(method);
  if (info.createGroup && setups.size() > 1) return info.createGroup(setups);
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  for (const MethodSetup& s : setups) morphs.push_back(info.create(s));
  return morphs;
}

}  // namespace sparsemorph
