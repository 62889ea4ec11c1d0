#pragma once
// The ways a morph can be evaluated, by the names morphrender, morphbench and the renderer share:
//   none             the base mesh drawn unmorphed (the benchmark's floor)
//   sparse           the GPU-driven sparse evaluator (morph_evaluator.h)
//   dense-compute    dense per-target deltas, a compute pass per vertex (dense_morph.h)
//   dense-attribute  dense deltas as vertex attributes summed in the vertex shader (dense_morph.h)
//   cpu              multi-threaded sparse accumulate on the CPU plus upload (cpu_morph.h)
#include <optional>
#include <span>
#include <string_view>

namespace sparsemorph {

enum class MorphMethod { None, Sparse, DenseCompute, DenseAttribute, Cpu };

const char* methodName(MorphMethod method);
std::optional<MorphMethod> parseMorphMethod(std::string_view name);
std::span<const MorphMethod> allMorphMethods();  // in the order above

}  // namespace sparsemorph
