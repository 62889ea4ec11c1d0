// Skins, node animation and skinning on the host: the samples' facts (../shared/gltf-samples
// README), posed vertices against an implementation of the glTF formulas written here in double
// precision from the spec (morph, then skin), and the loader's handling of primitive modes.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/assets/load_asset.h>
#include <sparsemorph/scene/skinning.h>
#include <sparsemorph/error.h>
#include <sparsemorph/scene/posed_scene.h>

#include "skin_reference.h"
#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;
using test::animationNamed;
using test::modesFile;
using test::poseError;
using test::sample;
TEST(Skinning, TheSampleSkinsLoadWithTheirFacts) {
  REQUIRE_SAMPLES();
  const MorphAsset simple = sample("SimpleSkin/glTF/SimpleSkin.gltf");
  ASSERT_EQ(simple.skins.size(), 1u);
  EXPECT_EQ(simple.skins[0].joints, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(simple.skins[0].inverseBindMatrices.size(), 2u);
  ASSERT_EQ(simple.animations.size(), 1u);
  ASSERT_EQ(simple.animations[0].nodeTracks.size(), 1u);
  EXPECT_EQ(simple.animations[0].nodeTracks[0].path, NodePath::Rotation);
  EXPECT_EQ(simple.animations[0].nodeTracks[0].interpolation, Interpolation::Linear);
  const AssetPrimitive& p = simple.meshes[0].primitives[0];
  EXPECT_EQ(p.geometry.vertexCount(), 10u);
  EXPECT_EQ(p.skin.influences, 4u);
  EXPECT_EQ(p.skin.maxJoint, 1);
  EXPECT_EQ(simple.nodes.at(0).skin, 0);

  const MorphAsset rigged = sample("RiggedSimple/glTF-Binary/RiggedSimple.glb");
  EXPECT_EQ(rigged.meshes[0].primitives[0].geometry.vertexCount(), 160u);
  ASSERT_EQ(rigged.skins.size(), 1u);
  EXPECT_EQ(rigged.skins[0].joints.size(), 2u);
  EXPECT_EQ(rigged.skins[0].skeleton, 3);
  EXPECT_EQ(rigged.animations.at(0).nodeTracks.size(), 3u);

  const MorphAsset man = sample("CesiumMan/glTF-Binary/CesiumMan.glb");
  EXPECT_EQ(man.meshes[0].primitives[0].geometry.vertexCount(), 3273u);
  EXPECT_EQ(man.skins.at(0).joints.size(), 19u);
  EXPECT_EQ(man.meshes[0].primitives[0].skin.maxJoint, 18);
  EXPECT_EQ(man.animations.at(0).nodeTracks.size(), 57u);

  const MorphAsset fox = sample("Fox/glTF-Binary/Fox.glb");
  EXPECT_EQ(fox.meshes[0].primitives[0].geometry.vertexCount(), 1728u);
  EXPECT_EQ(fox.skins.at(0).joints.size(), 24u);
  EXPECT_EQ(fox.meshes[0].primitives[0].skin.maxJoint, 23);
  ASSERT_EQ(fox.animations.size(), 3u);
  for (const char* name : {"Survey", "Walk", "Run"}) EXPECT_EQ(fox.animations[animationNamed(fox, name)].nodeTracks.size(), 21u);

  const MorphAsset quad = sample("QuadSkin_assimp/quad_skin.glb");
  const SkinWeights& q = quad.meshes[0].primitives[0].skin;
  ASSERT_EQ(q.influences, 12u);  // JOINTS_0..2
  const std::size_t expectedNonZero[4] = {10, 5, 4, 5};
  for (std::size_t v = 0; v < 4; ++v) {
    std::size_t nonZero = 0;
    double sum = 0;
    for (std::uint32_t k = 0; k < q.influences; ++k) {
      nonZero += q.weights[v * q.influences + k] != 0.0f;
      sum += q.weights[v * q.influences + k];
    }
    EXPECT_EQ(nonZero, expectedNonZero[v]) << "vertex " << v;
    EXPECT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
  }
}

TEST(Skinning, PosedVerticesMatchTheGltfFormulas) {
  REQUIRE_SAMPLES();
  const MorphAsset simple = sample("SimpleSkin/glTF/SimpleSkin.gltf");
  for (const float t : {0.0f, 0.75f, 2.2f, 100.0f}) EXPECT_LT(poseError(simple, 0, t), 1e-6) << "SimpleSkin at " << t;
  const MorphAsset rigged = sample("RiggedSimple/glTF-Binary/RiggedSimple.glb");
  EXPECT_LT(poseError(rigged, 0, 0.5f), 1e-6);
  const MorphAsset man = sample("CesiumMan/glTF-Binary/CesiumMan.glb");
  EXPECT_LT(poseError(man, 0, 1.0f), 1e-6);
  EXPECT_LT(poseError(man, kNoAnimation, 0.0f), 1e-6);
  const MorphAsset fox = sample("Fox/glTF-Binary/Fox.glb");
  EXPECT_LT(poseError(fox, animationNamed(fox, "Walk"), 0.3f), 1e-6);
  EXPECT_LT(poseError(fox, animationNamed(fox, "Run"), 0.41f), 1e-6);
  const MorphAsset cylinder = sample("BlenderIO_03_skinned_cylinder/03_skinned_cylinder.gltf");
  EXPECT_LT(poseError(cylinder, 0, 0.6f), 1e-6);
  // Skin and morph on one primitive: the morph first.
  const MorphAsset godette = sample("Godette_VRM/Godette_vrm_v4.vrm");
  std::vector<float> w(15, 0.0f);
  w[3] = 1.0f;    // blink_left
  w[10] = 0.6f;   // look_up
  EXPECT_LT(poseError(godette, kNoAnimation, 0.0f, w), 1e-6);
}

TEST(Skinning, QuaternionsAreNormalized) {
  REQUIRE_SAMPLES();
  // SimpleSkin's rotation keys are about 1.5e-4 off unit length.
  const MorphAsset simple = sample("SimpleSkin/glTF/SimpleSkin.gltf");
  const NodeTrack& keys = simple.animations[0].nodeTracks[0];
  std::size_t loosest = 0;
  double off = 0.0;
  for (std::size_t k = 0; k < keys.times.size(); ++k) {
    double length2 = 0.0;
    for (int c = 0; c < 4; ++c) length2 += double(keys.values[4 * k + c]) * keys.values[4 * k + c];
    if (std::fabs(std::sqrt(length2) - 1.0) > off) off = std::fabs(std::sqrt(length2) - 1.0), loosest = k;
  }
  EXPECT_GT(off, 1e-4);
  EXPECT_LT(poseError(simple, 0, keys.times[loosest]), 1e-6);
  EXPECT_GT(poseError(simple, 0, keys.times[loosest], {}, false), 5e-5) << "using the keys raw would move vertices";
}

NodeTrack track(NodePath path, Interpolation interpolation, std::vector<float> times, std::vector<float> values) {
  NodeTrack t;
  t.path = path;
  t.interpolation = interpolation;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}

TEST(Skinning, NodeTracksStepLerpSlerpAndCubicSplineAsTheSpecSays) {
  const NodeTrack step = track(NodePath::Translation, Interpolation::Step, {0, 1, 2}, {0, 0, 0, 1, 1, 1, 2, 2, 2});
  EXPECT_EQ(sampleNodeTrack(step, 1.0f), glm::vec4(1, 1, 1, 0)) << "an exact key time takes that key";
  EXPECT_EQ(sampleNodeTrack(step, 1.999f), glm::vec4(1, 1, 1, 0));
  EXPECT_EQ(sampleNodeTrack(step, -5.0f), glm::vec4(0, 0, 0, 0)) << "clamped before the first key";
  EXPECT_EQ(sampleNodeTrack(step, 9.0f), glm::vec4(2, 2, 2, 0)) << "clamped after the last";
  const NodeTrack lerp = track(NodePath::Scale, Interpolation::Linear, {0, 2}, {1, 1, 1, 3, 5, 7});
  EXPECT_EQ(sampleNodeTrack(lerp, 1.0f), glm::vec4(2, 3, 4, 0));
  // A quarter turn about z, halfway: an eighth turn; the same with the end key negated (q and -q
  // are one rotation: slerp takes the short way).
  const float h = std::sqrt(0.5f);
  for (const float sign : {1.0f, -1.0f}) {
    const NodeTrack turn = track(NodePath::Rotation, Interpolation::Linear, {0, 1}, {0, 0, 0, 1, 0, 0, sign * h, sign * h});
    const glm::vec4 q = sampleNodeTrack(turn, 0.5f);
    const float e = static_cast<float>(std::sin(std::numbers::pi / 8)), c = static_cast<float>(std::cos(std::numbers::pi / 8));
    EXPECT_NEAR(q.z, e, 1e-6f);
    EXPECT_NEAR(q.w, c, 1e-6f);
    EXPECT_NEAR(glm::length(q), 1.0f, 1e-6f);
  }
  // Off-unit keys come out unit length.
  const NodeTrack loose = track(NodePath::Rotation, Interpolation::Step, {0}, {0, 0, 0, 2});
  EXPECT_EQ(sampleNodeTrack(loose, 0.0f), glm::vec4(0, 0, 0, 1));
  // CUBICSPLINE (in-tangent, value, out-tangent per key): with zero tangents halfway is the
  // middle; a tangent bends it by td * (s^3 - 2 s^2 + s) * b = 2 * 0.125 * 4 = 1.
  const NodeTrack cubic = track(NodePath::Translation, Interpolation::CubicSpline, {0, 2},
                                {0, 0, 0, 0, 0, 0, 4, 0, 0, 0, 0, 0, 2, 2, 2, 0, 0, 0});
  const glm::vec4 mid = sampleNodeTrack(cubic, 1.0f);
  EXPECT_NEAR(mid.x, 2.0f, 1e-6f);
  EXPECT_NEAR(mid.y, 1.0f, 1e-6f);
}

TEST(Skinning, StripsAndFansBecomeTrianglesAndPointsAreSkippedWithAWarning) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  const MorphAsset a = loadGltf(dir.write("modes.gltf", modesFile(buffer).dump()));
  ASSERT_EQ(a.meshes[0].primitives.size(), 2u);
  EXPECT_EQ(a.meshes[0].primitives[0].geometry.indices, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
  EXPECT_EQ(a.meshes[0].primitives[1].geometry.indices, (std::vector<std::uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0}));
  EXPECT_EQ(a.meshes[0].primitives[1].primitive, 1u);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_THAT(a.warnings[0], HasSubstr("mesh 0 primitive 2 has mode 0"));
}

TEST(Skinning, AJointPastTheSkinIsAnErrorNamingBoth) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  nlohmann::json gltf = modesFile(buffer);
  gltf["meshes"][0]["primitives"] = {{{"attributes", {{"POSITION", 0}, {"JOINTS_0", 1}, {"WEIGHTS_0", 2}}}, {"mode", 5}}};
  gltf["nodes"] = {{{"mesh", 0}, {"skin", 0}}, {{"name", "a"}}, {{"name", "b"}}};
  gltf["skins"] = {{{"joints", {1, 2}}}};
  try {
    loadGltf(dir.write("joints.gltf", gltf.dump()));
    FAIL() << "loaded";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("joints.gltf"));
    EXPECT_THAT(e.what(), HasSubstr("mesh 0 primitive 0 names joint 5"));
    EXPECT_THAT(e.what(), HasSubstr("skin 0 has 2 joints"));
  }
  gltf["meshes"][0]["primitives"][0]["attributes"].erase("WEIGHTS_0");
  EXPECT_THROW(loadGltf(dir.write("half.gltf", gltf.dump())), Error);
}

}  // namespace
}  // namespace sparsemorph
