// Morphs a face-sized mesh on the GPU from its sparse deltas, by the evaluator and by a method
// named at run time, and checks both against the CPU reference. Exit code 0 on a match.
#include <cmath>
#include <cstdio>
#include <vector>

#include <sparsemorph/core.h>

using namespace sparsemorph;

// Every position within the stated precision bound of the reference's.
bool matches(const std::vector<MorphVertex>& posed, const ReferencePose& ref, double bound) {
  for (std::size_t v = 0; v < posed.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      if (!(std::fabs(posed[v].position[c] - ref.positions[v][c]) <= bound)) return false;
    }
  }
  return true;
}

int main() try {
  // 2,000 vertices, 8 targets each moving 10% of them; 4 targets active, weights in [-0.5, 1.5].
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 8, .density = 0.1, .seed = 1});
  const std::vector<float> weights = makeRandomWeights(8, 4, 2);
  Context context;  // headless Vulkan: lavapipe, or SPARSEMORPH_DEVICE=name|index

  MorphEvaluator evaluator(context.device(), mesh);  // the sparse deltas, uploaded once
  MorphInstance face = evaluator.createInstance();   // one set of weights and its results
  face.setWeights(weights);
  context.submitAndWait([&](VkCommandBuffer cmd) { face.record(cmd); });  // into your command buffer

  const GpuMesh base(context.device(), mesh);  // any method by name, on the mesh shared by all
  const auto morph = createMorph("sparse-vertex", {mesh, base});
  morph->setWeights(weights);

  const ReferencePose reference = evaluateReference(mesh, weights);  // double precision, on the host
  const double bound = precisionBound(mesh, weights).position + 1e-6;
  const bool ok = matches(face.readOutput(), reference, bound) && matches(morph->readBack(), reference, bound);
  std::printf("%u vertices on %s: %s the reference within %.2g (built as C++ %ld)\n", mesh.vertexCount(),
              context.deviceName().c_str(), ok ? "match" : "DIFFER from", bound, static_cast<long>(__cplusplus));
  return ok ? 0 : 1;
} catch (const Error& e) {
  std::fprintf(stderr, "evaluate: %s\n", e.what());
  return 1;
}
