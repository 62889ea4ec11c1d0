// Morphs a small procedural mesh through the installed core (the sparse evaluator, and a dense
// method on the same GpuMesh) and checks both against the reference; exit code 0 on a match.
#include <cmath>
#include <cstdio>

#include <sparsemorph/core.h>

namespace {

bool matches(const sparsemorph::MorphMesh& mesh, const std::vector<sparsemorph::MorphVertex>& out,
             const sparsemorph::ReferencePose& ref, double bound, const char* what) {
  for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    for (int c = 0; c < 3; ++c) {
      if (std::fabs(out[v].position[c] - ref.positions[v][c]) > bound) {
        std::printf("consumer: %s: vertex %u differs from the reference\n", what, v);
        return false;
      }
    }
  }
  return true;
}

}  // namespace

int main() {
  using namespace sparsemorph;
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 8, .density = 0.1, .seed = 1});
  const auto weights = makeRandomWeights(8, 4, 2);
  Context context;
  MorphEvaluator evaluator(context.device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const auto ref = evaluateReference(mesh, weights);
  const double bound = precisionBound(mesh, weights).position + 1e-6;
  if (!matches(mesh, instance.readOutput(), ref, bound, "sparse")) return 1;
  const GpuMesh gpu(context.device(), mesh);
  const auto dense = createMorph("dense-compute", {mesh, gpu});
  dense->setWeights(weights);
  if (!matches(mesh, dense->readBack(), ref, bound, "dense-compute")) return 1;
  std::printf("consumer: %u vertices match the reference on %s (sparse, dense-compute; C++ %ld)\n", mesh.vertexCount(),
              context.deviceName().c_str(), static_cast<long>(__cplusplus));
  return 0;
}
