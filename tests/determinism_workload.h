#pragma once
// The workload both determinism tests evaluate: heavy overlap (every vertex hit by ~20 targets),
// so the order in which atomics land differs from run to run while the sums must not.
#include <cstddef>
#include <cstring>
#include <vector>

#include <sparsemorph/sparsemorph.h>

namespace sparsemorph::test {

inline MorphMesh determinismMesh() {
  return makeProceduralMesh({.vertices = 20000, .targets = 40, .density = 0.5, .seed = 77});
}
inline std::vector<float> determinismWeights() { return makeRandomWeights(40, 40, 78, -1.0f, 2.0f); }

// The accumulator followed by the finalized vertices, as raw bytes.
inline std::vector<std::byte> evaluationBytes(Context& context, const MorphMesh& mesh,
                                              const std::vector<float>& weights) {
  MorphEvaluator evaluator(context.device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const auto accum = instance.readAccumulator();
  const auto out = instance.readOutput();
  std::vector<std::byte> bytes(accum.size() * 8 + out.size() * sizeof(MorphVertex));
  std::memcpy(bytes.data(), accum.data(), accum.size() * 8);
  std::memcpy(bytes.data() + accum.size() * 8, out.data(), out.size() * sizeof(MorphVertex));
  return bytes;
}

}  // namespace sparsemorph::test
