// The heat-map shading (Shading::Heat): the fused sparse path colours the vertices a target moves
// and leaves the rest grey; with nothing active, or a method that does not know the move, all grey.
#include <algorithm>

#include <gtest/gtest.h>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

struct Counts {
  std::size_t coloured = 0;  // a hue: the channels differ
  std::size_t grey = 0;      // shaded grey: the mesh, unmoved
};

Counts countHues(const Image& image, const glm::vec4& background) {
  Counts c;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    const float r = image.rgba[i], g = image.rgba[i + 1], b = image.rgba[i + 2];
    if (std::abs(r - background.r) < 1e-3f && std::abs(g - background.g) < 1e-3f) continue;
    const float spread = std::max({r, g, b}) - std::min({r, g, b});
    (spread > 0.08f ? c.coloured : c.grey) += 1;
  }
  return c;
}

TEST_F(GpuTest, HeatShadingColoursWhatTheTargetMovesAndNothingElse) {
  // One target moving a band of 25% of the sphere.
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 1, .density = 0.25, .seed = 6});
  const GpuMesh gpu(context().device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 128;
  settings.shading = Shading::Heat;
  settings.camera.yawDegrees = 0.0f;
  OffscreenRenderer renderer(context().device(), settings);
  const auto render = [&](const char* method, float weight) {
    const auto morph = createMorph(method, {mesh, gpu});
    const std::vector<float> w{weight};
    morph->setWeights(w);
    const DrawItem item{morph.get()};
    return countHues(renderer.render(std::span<const DrawItem>(&item, 1), conservativeBounds(mesh, w)),
                     settings.background);
  };
  const Counts moved = render("sparse", 1.0f);
  EXPECT_GT(moved.coloured, 200u) << "the band the target moves";
  EXPECT_GT(moved.grey, 200u) << "the rest of the sphere";
  const Counts rest = render("sparse", 0.0f);
  EXPECT_EQ(rest.coloured, 0u);
  EXPECT_GT(rest.grey, 1000u);
  const Counts dense = render("dense-attribute", 1.0f);
  EXPECT_EQ(dense.coloured, 0u) << "only the fused sparse path knows how far each vertex moved";
}

}  // namespace
}  // namespace sparsemorph::test
