// Morphs a small procedural mesh through the installed library and checks it against the
// reference; exit code 0 on a match.
#include <cmath>
#include <cstdio>

#include <sparsemorph/sparsemorph.h>

int main() {
  using namespace sparsemorph;
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 8, .density = 0.1, .seed = 1});
  const auto weights = makeRandomWeights(8, 4, 2);
  Context context;
  MorphEvaluator evaluator(context.device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  context.submitAndWait([&](VkCommandBuffer cmd) { instance.record(cmd); });
  const auto out = instance.readOutput();
  const auto ref = evaluateReference(mesh, weights);
  const double bound = precisionBound(mesh, weights).position + 1e-6;
  for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    for (int c = 0; c < 3; ++c) {
      if (std::fabs(out[v].position[c] - ref.positions[v][c]) > bound) {
        std::printf("consumer: vertex %u differs from the reference\n", v);
        return 1;
      }
    }
  }
  std::printf("consumer: %u vertices match the reference on %s\n", mesh.vertexCount(), context.deviceName().c_str());
  return 0;
}
