#pragma once
// The workload both determinism tests evaluate: heavy overlap (every vertex hit by ~20 targets),
// so the order in which atomics land differs from run to run while the sums must not.
#include <cstddef>
#include <cstring>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include "sparse_inspection.h"

namespace sparsemorph::test {

inline MorphMesh determinismMesh() {
  return makeProceduralMesh({.vertices = 20000, .targets = 40, .density = 0.5, .seed = 77});
}
inline std::vector<float> determinismWeights() { return makeRandomWeights(40, 40, 78, -1.0f, 2.0f); }

// The accumulator followed by the finalized vertices, then sparse-vertex's posed vertices (its
// pose pass: the vertex stage's gather, written out), as raw bytes.
inline std::vector<std::byte> evaluationBytes(Context& context, const MorphMesh& mesh,
                                              const std::vector<float>& weights) {
  MorphEvaluator evaluator(context.device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const auto accum = SparseInspection::readAccumulator(instance);
  const auto out = instance.readOutput();
  const GpuMesh gpu(context.device(), mesh);
  const auto vertex = createMorph("sparse-vertex", {mesh, gpu});
  vertex->setWeights(weights);
  const std::vector<MorphVertex> posed = vertex->readBack();
  std::vector<std::byte> bytes(accum.size() * 8 + (out.size() + posed.size()) * sizeof(MorphVertex));
  std::byte* at = bytes.data();
  std::memcpy(at, accum.data(), accum.size() * 8);
  at += accum.size() * 8;
  std::memcpy(at, out.data(), out.size() * sizeof(MorphVertex));
  std::memcpy(at + out.size() * sizeof(MorphVertex), posed.data(), posed.size() * sizeof(MorphVertex));
  return bytes;
}

}  // namespace sparsemorph::test
