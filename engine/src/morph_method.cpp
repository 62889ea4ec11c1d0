#include "sparsemorph/morph_method.h"

namespace sparsemorph {

namespace {
constexpr MorphMethod kMethods[] = {MorphMethod::None, MorphMethod::Sparse, MorphMethod::DenseCompute,
                                    MorphMethod::DenseAttribute, MorphMethod::Cpu};
}

const char* methodName(MorphMethod method) {
  switch (method) {
    case MorphMethod::None:
      return "none";
    case MorphMethod::Sparse:
      return "sparse";
    case MorphMethod::DenseCompute:
      return "dense-compute";
    case MorphMethod::DenseAttribute:
      return "dense-attribute";
    case MorphMethod::Cpu:
      return "cpu";
  }
  return "?";
}

std::optional<MorphMethod> parseMorphMethod(std::string_view name) {
  for (MorphMethod m : kMethods) {
    if (name == methodName(m)) return m;
  }
  return std::nullopt;
}

std::span<const MorphMethod> allMorphMethods() { return kMethods; }

}  // namespace sparsemorph
