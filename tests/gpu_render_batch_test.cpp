// Batches of images, on lavapipe under validation: a PosedScene of many poses drawn by
// OffscreenRenderer::renderBatch gives each pose the pixels a scene of one pose gives it (the
// Python module's render_batch stands on this), over several submissions and methods, for a
// skinned and morphed character too; depth is the distance along the view axis, and zero exactly
// where nothing was drawn.
#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "run_command.h"
#include "sample_files.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;
const std::string kMorphrender = SPARSEMORPH_MORPHRENDER;

struct PosedFrame {
  PoseRequest request;
  Camera camera;
};

// Each frame drawn alone: a scene of one pose and a renderer with the frame's camera.
Image renderAlone(const GpuDevice& device, const MorphAsset& asset, const PosedFrame& frame, RenderSettings settings,
                  const std::string& method) {
  settings.camera = frame.camera;
  const auto weights = resolveMeshWeights(asset, frame.request);
  PosedScene scene(device, asset, {.method = method});
  scene.setWeights(weights);
  scene.setNodeWorlds(resolveNodeWorlds(asset, frame.request));
  OffscreenRenderer renderer(device, settings);
  return renderer.render(scene.drawItems(), scene.bounds(weights));
}

// The frames drawn together by the library's batch renderer (AssetRenderer: a scene of as many
// poses as a submission draws, `batchFrames` to a submission), each framed as renderAlone frames it.
std::vector<RenderedFrame> renderTogether(const GpuDevice& device, const MorphAsset& asset,
                                          const std::vector<PosedFrame>& frames, RenderSettings settings,
                                          const std::string& method, bool depth = false) {
  AssetRenderer renderer(device, {.render = settings, .scene = {.method = method}});
  PosedScene framing(device, asset, {.method = method});
  std::vector<AssetFrame> batch;
  for (const PosedFrame& f : frames) {
    const auto weights = resolveMeshWeights(asset, f.request);
    std::vector<glm::mat4> worlds = resolveNodeWorlds(asset, f.request);
    framing.setWeights(weights);
    framing.setNodeWorlds(worlds);
    batch.push_back({weights, std::move(worlds), f.camera, framing.bounds(weights)});
  }
  std::vector<RenderedFrame> out(frames.size());
  renderer.render(asset, batch, depth, [&](std::size_t i, const FrameReadback& frame) {
    out[i].color = frame.color();
    out[i].depth.assign(frame.depth.begin(), frame.depth.end());
  });
  return out;
}

std::vector<PosedFrame> headFrames() {
  std::vector<PosedFrame> frames(3);
  frames[0].request.namedWeights = {{"jawOpen", 1.0f}, {"mouthSmileLeft", 0.7f}};
  frames[1].request.namedWeights = {{"browDownLeft", -0.5f}, {"eyeBlinkRight", 1.0f}};
  frames[1].camera.yawDegrees = -35.0f;
  frames[2].camera = {.yawDegrees = 90.0f, .pitchDegrees = -10.0f, .distance = 0.0f, .fovDegrees = 40.0f};
  return frames;
}

class RenderBatchMethods : public GpuTest, public ::testing::WithParamInterface<const char*> {};

// Two to a submission: the third frame is drawn in a second submission, from the evaluation the
// first recorded for all three.
TEST_P(RenderBatchMethods, EveryPoseOfABatchHasThePixelsOfItsOwnRender) {
  SKIP_UNLESS_DEVICE_HAS(morphMethod(GetParam()).needs);
  const MorphAsset head = loadAsset(kRoot / "assets/head/head.glb");
  const std::vector<PosedFrame> frames = headFrames();
  RenderSettings settings;
  settings.width = 96;
  settings.height = 80;
  settings.batchFrames = 2;
  std::vector<RenderedFrame> together;
  SKIP_IF_THE_PROFILE_REFUSES(together = renderTogether(context().device(), head, frames, settings, GetParam()));
  ASSERT_EQ(together.size(), frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(together[f].color.rgba, renderAlone(context().device(), head, frames[f], settings, GetParam()).rgba)
        << "frame " << f;
    EXPECT_TRUE(together[f].depth.empty());
  }
  EXPECT_NE(together[0].color.rgba, together[1].color.rgba);
}

INSTANTIATE_TEST_SUITE_P(Methods, RenderBatchMethods, ::testing::Values("sparse", "dense-attribute", "cpu"));

TEST_F(GpuTest, ASkinnedAndMorphedCharacterBatchesWithMultisampling) {
  REQUIRE_SAMPLES();
  const MorphAsset godette = loadAsset(kSamples / "Godette_VRM/Godette_vrm_v4.vrm");
  std::vector<PosedFrame> frames(2);
  frames[0].request.namedWeights = {{"blink_left", 1.0f}};
  frames[1].request.namedWeights = {{"ah", 0.8f}, {"look_up", 0.5f}};
  frames[1].camera.yawDegrees = 160.0f;
  RenderSettings settings;
  settings.width = settings.height = 64;
  settings.samples = 4;
  settings.batchFrames = 2;
  const auto together = renderTogether(context().device(), godette, frames, settings, "sparse", true);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(together[f].color.rgba, renderAlone(context().device(), godette, frames[f], settings, "sparse").rgba)
        << "frame " << f;
    ASSERT_EQ(together[f].depth.size(), 64u * 64u);
  }
}

// A quad facing the camera at a known distance: every covered pixel's depth is that distance,
// and the depth is zero exactly where the colour is the background's.
TEST_F(GpuTest, DepthIsTheDistanceAlongTheViewAxisAndZeroWhereNothingWasDrawn) {
  MorphMesh quad;
  quad.name = "quad";
  quad.positions = {{-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f}};
  quad.normals.assign(4, glm::vec3(0.0f, 0.0f, 1.0f));
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.targets.push_back({"slide", {{2, {0.1f, 0.2f, 0.0f}, {0.0f, 0.0f, 0.0f}}}});  // stays in z = 0
  const GpuMesh gpu(context().device(), quad);
  const auto morph = createMorph("sparse", {quad, gpu});
  morph->setWeights(std::vector<float>{1.0f});
  const DrawItem item{morph.get()};
  for (const std::uint32_t samples : {1u, 4u}) {
    RenderSettings settings;
    settings.width = 80;
    settings.height = 64;
    settings.samples = samples;
    OffscreenRenderer renderer(context().device(), settings);
    const Camera camera{.yawDegrees = 0.0f, .pitchDegrees = 0.0f, .distance = 3.0f, .fovDegrees = 30.0f};
    const FrameRequest frame{{&item, 1}, conservativeBounds(quad, std::vector<float>{1.0f}), camera};
    const auto out = renderer.renderBatch({&frame, 1}, true);
    ASSERT_EQ(out.size(), 1u);
    ASSERT_EQ(out[0].depth.size(), std::size_t(80) * 64);
    // The camera looks at the bounds' centre from 3 units out along +z: the plane z = 0 lies
    // 3 - centre.z = 3 units away.
    std::size_t covered = 0;
    for (std::size_t i = 0; i < out[0].depth.size(); ++i) {
      const float d = out[0].depth[i];
      const float* rgba = &out[0].color.rgba[i * 4];
      const bool background = std::abs(rgba[0] - settings.background.r) < 1e-3f &&
                              std::abs(rgba[1] - settings.background.g) < 1e-3f &&
                              std::abs(rgba[2] - settings.background.b) < 1e-3f;
      if (samples == 1) EXPECT_EQ(d == 0.0f, background) << "pixel " << i;
      if (d == 0.0f) continue;
      ++covered;
      EXPECT_NEAR(d, 3.0f, 3e-4f) << "pixel " << i << ", " << samples << " samples";
    }
    EXPECT_GT(covered, std::size_t(80) * 64 / 10);
    EXPECT_LT(covered, std::size_t(80) * 64 * 9 / 10);
    RenderSettings alone = settings;
    alone.camera = camera;
    OffscreenRenderer single(context().device(), alone);
    EXPECT_EQ(single.render({&item, 1}, frame.framing).rgba, out[0].color.rgba) << "reading depth changes no colour";
  }
}

TEST_F(GpuTest, BatchSizesAndPosesOutOfRangeAreClearErrors) {
  const MorphAsset head = loadAsset(kRoot / "assets/head/head.glb");
  RenderSettings settings;
  settings.width = settings.height = 16;
  settings.batchFrames = 0;
  EXPECT_THAT([&] { OffscreenRenderer r(context().device(), settings); },
              ::testing::ThrowsMessage<Error>(HasSubstr("batchFrames must be 1 to 256, not 0")));
  settings.batchFrames = kMaxBatchFrames + 1;
  EXPECT_THROW(OffscreenRenderer(context().device(), settings), Error);
  SceneOptions options;
  options.poses = 0;
  EXPECT_THAT([&] { PosedScene s(context().device(), head, options); },
              ::testing::ThrowsMessage<Error>(HasSubstr("poses must be 1 to")));
  options.poses = 2;
  PosedScene scene(context().device(), head, options);
  EXPECT_EQ(scene.poseCount(), 2u);
  const auto weights = resolveMeshWeights(head, {});
  EXPECT_THAT([&] { scene.setWeights(weights, 2); },
              ::testing::ThrowsMessage<Error>(HasSubstr("pose 2 is out of range: the scene holds 2 (SceneOptions::poses)")));
  EXPECT_THROW(scene.drawItems(5), Error);
  scene.setWeights(weights, 1);  // and the scene goes on
  EXPECT_EQ(scene.drawItems(1).size(), scene.drawItems(0).size());
  EXPECT_NE(scene.drawItems(1)[0].morph, scene.drawItems(0)[0].morph);
}

// The CLI's --depth and --mask: the depth renderBatch reads for the same pose, as 32-bit floats,
// and where it is nonzero.
TEST_F(GpuTest, MorphrenderWritesTheDepthAndMaskOfItsPose) {
  const MorphAsset head = loadAsset(kRoot / "assets/head/head.glb");
  TempDir dir;
  const std::string common = kMorphrender + " " + (kRoot / "assets/head/head.glb").string() +
                             " --weight jawOpen=1 --size 48x40 --camera 30,5 --frame pose";  // as renderTogether frames
  const CommandResult r = runCommand(common + " --depth " + (dir.path() / "d.exr").string() + " --mask " +
                                     (dir.path() / "m.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::vector<PosedFrame> frames(1);
  frames[0].request.namedWeights = {{"jawOpen", 1.0f}};
  frames[0].camera = {.yawDegrees = 30.0f, .pitchDegrees = 5.0f};
  RenderSettings settings;
  settings.width = 48;
  settings.height = 40;
  const auto expected = renderTogether(context().device(), head, frames, settings, "sparse", true);
  const Image depth = loadImage(dir.path() / "d.exr");
  const Image mask = loadImage(dir.path() / "m.png");
  ASSERT_EQ(depth.rgba.size(), std::size_t(48) * 40 * 4);
  std::size_t covered = 0;
  for (std::size_t p = 0; p < expected[0].depth.size(); ++p) {
    ASSERT_EQ(depth.rgba[p * 4], expected[0].depth[p]) << "pixel " << p;
    ASSERT_EQ(mask.rgba[p * 4], expected[0].depth[p] > 0.0f ? 1.0f : 0.0f) << "pixel " << p;
    covered += expected[0].depth[p] > 0.0f;
  }
  EXPECT_GT(covered, 0u);
  const CommandResult png = runCommand(common + " --depth " + (dir.path() / "d.png").string());
  EXPECT_EQ(png.exitCode, 1);
  EXPECT_THAT(png.output, HasSubstr("d.png: depth is written as 32-bit floats: name an .exr or .tif file"));
  const CommandResult sheet = runCommand(common + " --contact-sheet - --mask " + (dir.path() / "m2.png").string());
  EXPECT_EQ(sheet.exitCode, 2);
  EXPECT_THAT(sheet.output, HasSubstr("--depth and --mask go with a pose's render"));
}

}  // namespace
}  // namespace sparsemorph::test
