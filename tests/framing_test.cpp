// What a camera frames (scene/framing.h): the asset at rest whatever the weights, an animation
// over its whole span, one mesh by name, a point; yaw measured from the model's front.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>
#include <sparsemorph/error.h>
#include <sparsemorph/scene/framing.h>

namespace sparsemorph {
namespace {

const std::filesystem::path kHead = std::filesystem::path(SPARSEMORPH_ASSETS_DIR) / "head" / "head.glb";

bool contains(const Bounds& outer, const Bounds& inner) {
  for (int c = 0; c < 3; ++c) {
    if (inner.min[c] < outer.min[c] - 1e-6f || inner.max[c] > outer.max[c] + 1e-6f) return false;
  }
  return true;
}

PoseRequest jawOpen(float w) {
  PoseRequest r;
  r.namedWeights = {{"jawOpen", w}};
  return r;
}

TEST(Framing, RestIgnoresTheWeightsAndPoseFollowsThem) {
  const MorphAsset head = loadGltf(kHead);
  const Bounds rest = framingBounds(head, {});
  const Bounds open = framingBounds(head, jawOpen(1.0f));
  EXPECT_EQ(rest.min, open.min);
  EXPECT_EQ(rest.max, open.max);
  const Bounds posed = framingBounds(head, jawOpen(1.0f), {.mode = FrameMode::Pose});
  EXPECT_NE(posed.min, rest.min);  // the jaw reaches below the head at rest
  EXPECT_TRUE(contains(posed, rest));
  const Bounds same = assetBounds(head, resolveMeshWeights(head, jawOpen(1.0f)), resolveNodeWorlds(head, {}));
  EXPECT_EQ(posed.min, same.min);
  EXPECT_EQ(posed.max, same.max);
}

TEST(Framing, AnAnimationIsFramedOnceOverItsWholeSpan) {
  const MorphAsset head = loadGltf(kHead);
  ASSERT_FALSE(head.animations.empty());
  PoseRequest at;
  at.time = 0.0f;
  const Bounds whole = framingBounds(head, at);
  for (const float t : {0.5f, 1.7f, 3.0f}) {
    at.time = t;
    const Bounds again = framingBounds(head, at);
    EXPECT_EQ(again.min, whole.min);
    EXPECT_EQ(again.max, whole.max);
    EXPECT_TRUE(contains(whole, framingBounds(head, at, {.mode = FrameMode::Pose}))) << t;
  }
}

TEST(Framing, LookAtAMeshOrAPointAndUnknownNamesAreErrors) {
  const MorphAsset head = loadGltf(kHead);
  ASSERT_FALSE(head.meshes.empty());
  const Bounds all = framingBounds(head, {});
  const Bounds mesh = framingBounds(head, {}, {.lookAt = head.meshes[0].name});
  EXPECT_TRUE(contains(all, mesh));
  const Bounds aimed = framingBounds(head, {}, {.point = glm::vec3(1.0f, 2.0f, 3.0f)});
  EXPECT_NEAR(0.5f * (aimed.min.x + aimed.max.x), 1.0f, 1e-5f);
  EXPECT_NEAR(0.5f * (aimed.min.z + aimed.max.z), 3.0f, 1e-5f);
  EXPECT_NEAR(aimed.max.y - aimed.min.y, all.max.y - all.min.y, 1e-5f);  // the distance frames the asset
  try {
    framingBounds(head, {}, {.lookAt = head.meshes[0].name + "x"});
    FAIL() << "an unknown name was framed";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("no drawn node or mesh named '" + head.meshes[0].name + "x'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean '" + head.meshes[0].name + "'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(frameModeNamed("rest"), FrameMode::Rest);
  EXPECT_EQ(frameModeNamed("pose"), FrameMode::Pose);
  EXPECT_FALSE(frameModeNamed("Pose"));
}

TEST(Framing, YawIsMeasuredFromTheModelsFront) {
  MorphAsset asset;
  Camera camera;
  camera.yawDegrees = 20.0f;
  EXPECT_FLOAT_EQ(facingFront(asset, camera).yawDegrees, 20.0f);  // glTF: +Z
  asset.front = glm::vec3(0.0f, 0.0f, -1.0f);                     // a VRM 0.x avatar
  EXPECT_FLOAT_EQ(facingFront(asset, camera).yawDegrees, 200.0f);
  const std::filesystem::path godette =
      std::filesystem::path(SPARSEMORPH_GLTF_SAMPLES) / "Godette_VRM" / "Godette_vrm_v4.vrm";
  if (!std::filesystem::exists(godette)) GTEST_SKIP() << godette << " is absent";
  EXPECT_EQ(loadGltf(godette).front, glm::vec3(0.0f, 0.0f, -1.0f));
  EXPECT_EQ(loadGltf(kHead).front, glm::vec3(0.0f, 0.0f, 1.0f));
}

}  // namespace
}  // namespace sparsemorph
