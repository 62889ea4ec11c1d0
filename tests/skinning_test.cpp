// Skins, node animation and skinning on the host: the samples' facts (../shared/gltf-samples
// README), posed vertices against an implementation of the glTF formulas written here in double
// precision from the spec (morph, then skin), and the loader's handling of primitive modes.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/assets/morph_asset.h>
#include <sparsemorph/assets/skinning.h>
#include <sparsemorph/error.h>
#include <sparsemorph/scene/posed_scene.h>

#include "gltf_builder.h"
#include "sample_files.h"
#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;
using Mat = std::array<double, 16>;  // column-major, as glTF

// ---- the reference: glTF 2.0 "Nodes and Hierarchy", "Animations", "Skins", by hand --------
Mat multiply(const Mat& a, const Mat& b) {
  Mat out{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      for (int k = 0; k < 4; ++k) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
    }
  }
  return out;
}

// T * R * S. `normalize` false uses the quaternion as it is, as a loader that skips normalizing
// would (the rotation then also scales by its squared length).
Mat trs(const double t[3], double x, double y, double z, double w, const double s[3], bool normalize = true) {
  if (normalize) {
    const double n = std::sqrt(x * x + y * y + z * z + w * w);
    x /= n, y /= n, z /= n, w /= n;
  }
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),  // column 0
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),  // column 1
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  Mat m{};
  for (int c = 0; c < 3; ++c) {
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[c * 3 + row] * s[c];
  }
  m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
  return m;
}

// A node channel at time t: LINEAR (slerp by the angle formula for rotations) or STEP, clamped.
std::array<double, 4> sample(const NodeTrack& track, double t) {
  const std::size_t n = track.path == NodePath::Rotation ? 4 : 3;
  const auto& k = track.times;
  std::size_t i = 0;
  while (i + 1 < k.size() && k[i + 1] <= t) ++i;
  auto at = [&](std::size_t key) {
    std::array<double, 4> v{0, 0, 0, 0};
    for (std::size_t c = 0; c < n; ++c) v[c] = track.values[key * n + c];
    return v;
  };
  std::array<double, 4> a = at(i);
  if (t > k.front() && i + 1 < k.size() && track.interpolation == Interpolation::Linear) {
    const std::array<double, 4> b = at(i + 1);
    const double s = (t - k[i]) / (k[i + 1] - k[i]);
    if (s == 0.0) return a;  // on a key: the key as stored (trs normalizes it, or not)
    if (n == 4) {
      double la = 0, lb = 0, d = 0;
      for (int c = 0; c < 4; ++c) la += a[c] * a[c], lb += b[c] * b[c];
      std::array<double, 4> bb = b;
      for (int c = 0; c < 4; ++c) a[c] /= std::sqrt(la), bb[c] /= std::sqrt(lb), d += a[c] * bb[c];
      if (d < 0) for (int c = 0; c < 4; ++c) bb[c] = -bb[c], d = -d;
      const double angle = std::acos(std::min(1.0, d));
      for (int c = 0; c < 4; ++c) {
        a[c] = angle < 1e-9 ? a[c] + s * (bb[c] - a[c])
                            : (std::sin((1 - s) * angle) * a[c] + std::sin(s * angle) * bb[c]) / std::sin(angle);
      }
    } else {
      for (int c = 0; c < 3; ++c) a[c] += s * (b[c] - a[c]);
    }
  }
  return a;
}

std::vector<Mat> referenceWorlds(const MorphAsset& asset, std::size_t animation, double time, bool normalize = true) {
  const std::size_t count = asset.sceneNodes.size();
  std::vector<Mat> local(count);
  for (std::size_t i = 0; i < count; ++i) {
    const SceneNode& node = asset.sceneNodes[i];
    double t[3] = {node.translation.x, node.translation.y, node.translation.z};
    double s[3] = {node.scale.x, node.scale.y, node.scale.z};
    std::array<double, 4> q = {node.rotation.x, node.rotation.y, node.rotation.z, node.rotation.w};
    if (animation < asset.animations.size()) {
      for (const NodeTrack& track : asset.animations[animation].nodeTracks) {
        if (track.node != i) continue;
        const auto v = sample(track, time);
        if (track.path == NodePath::Translation) t[0] = v[0], t[1] = v[1], t[2] = v[2];
        if (track.path == NodePath::Scale) s[0] = v[0], s[1] = v[1], s[2] = v[2];
        if (track.path == NodePath::Rotation) q = v;
      }
    }
    local[i] = trs(t, q[0], q[1], q[2], q[3], s, normalize);
    if (node.hasMatrix) for (int e = 0; e < 16; ++e) local[i][e] = node.matrix[e / 4][e % 4];
  }
  std::vector<Mat> world(count);
  for (std::size_t i = 0; i < count; ++i) {
    Mat m = local[i];
    for (int p = asset.sceneNodes[i].parent; p >= 0; p = asset.sceneNodes[static_cast<std::size_t>(p)].parent) {
      m = multiply(local[static_cast<std::size_t>(p)], m);
    }
    world[i] = m;
  }
  return world;
}

// Base + sum of weighted position deltas, then the weighted sum of the joints' matrices.
std::vector<std::array<double, 3>> referencePose(const MorphAsset& asset, const AssetNode& node, const AssetPrimitive& p,
                                                 const std::vector<float>& weights, const std::vector<Mat>& worlds) {
  const MorphMesh& g = p.geometry;
  std::vector<std::array<double, 3>> v(g.vertexCount());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {g.positions[i].x, g.positions[i].y, g.positions[i].z};
  for (std::size_t t = 0; t < g.targets.size(); ++t) {
    for (const auto& d : g.targets[t].deltas) {
      for (int c = 0; c < 3; ++c) v[d.vertex][c] += double(weights[t]) * d.position[c];
    }
  }
  const AssetSkin& skin = asset.skins.at(static_cast<std::size_t>(node.skin));
  std::vector<Mat> joints;
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    Mat ibm;
    for (int e = 0; e < 16; ++e) ibm[e] = skin.inverseBindMatrices[j][e / 4][e % 4];
    joints.push_back(multiply(worlds[skin.joints[j]], ibm));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::array<double, 3> out{0, 0, 0};
    for (std::uint32_t k = 0; k < p.skin.influences; ++k) {
      const double w = p.skin.weights[i * p.skin.influences + k];
      const Mat& m = joints[p.skin.joints[i * p.skin.influences + k]];
      for (int r = 0; r < 3; ++r) out[r] += w * (m[r] * v[i][0] + m[4 + r] * v[i][1] + m[8 + r] * v[i][2] + m[12 + r]);
    }
    v[i] = out;
  }
  return v;
}

// The library's pose of the first skinned node's first primitive, against the reference, as the
// largest distance over the bounding-box diagonal of the reference.
double poseError(const MorphAsset& asset, std::size_t animation, float time, const std::vector<float>& weights = {},
                 bool normalizeReference = true) {
  const AssetNode* node = nullptr;
  for (const AssetNode& n : asset.nodes) {  // with weights: the node whose mesh has that many targets
    const auto& primitives = asset.meshes[n.mesh].primitives;
    const bool fits = weights.empty() || (!primitives.empty() && primitives[0].geometry.targetCount() == weights.size());
    if (n.skin >= 0 && !node && fits) node = &n;
  }
  if (!node) throw Error("no skinned node");
  const AssetPrimitive& p = asset.meshes[node->mesh].primitives.at(0);
  std::vector<float> w = weights.empty() ? std::vector<float>(p.geometry.targetCount(), 0.0f) : weights;
  const auto expected = referencePose(asset, *node, p, w, referenceWorlds(asset, animation, time, normalizeReference));
  std::vector<MorphVertex> actual(p.geometry.vertexCount());
  for (std::size_t i = 0; i < actual.size(); ++i) {
    glm::vec3 q = p.geometry.positions[i];
    for (std::size_t t = 0; t < p.geometry.targets.size(); ++t) {
      for (const auto& d : p.geometry.targets[t].deltas) if (d.vertex == i) q += w[t] * d.position;
    }
    actual[i] = {{q.x, q.y, q.z}, {p.geometry.normals[i].x, p.geometry.normals[i].y, p.geometry.normals[i].z}};
  }
  skinVertices(actual, p.skin, skinMatrices(asset, static_cast<std::size_t>(node->skin), poseNodes(asset, animation, time)));
  double worst = 0, lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (std::size_t i = 0; i < actual.size(); ++i) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) {
      d2 += std::pow(actual[i].position[c] - expected[i][c], 2);
      lo[c] = std::min(lo[c], expected[i][c]), hi[c] = std::max(hi[c], expected[i][c]);
    }
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst / std::sqrt(std::pow(hi[0] - lo[0], 2) + std::pow(hi[1] - lo[1], 2) + std::pow(hi[2] - lo[2], 2));
}

MorphAsset sample(const char* relative) { return loadGltf(test::kSamples / relative); }

std::size_t animationNamed(const MorphAsset& asset, const std::string& name) {
  for (std::size_t a = 0; a < asset.animations.size(); ++a) if (asset.animations[a].name == name) return a;
  throw Error("no animation " + name);
}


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

// A glTF with five positions drawn as a strip, a fan and points, and a skin of two joints.
nlohmann::json modesFile(std::vector<unsigned char>& buffer) {
  test::appendFloats(buffer, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0});
  buffer.insert(buffer.end(), {5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});  // JOINTS_0 u8
  test::appendFloats(buffer, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});  // WEIGHTS_0
  const nlohmann::json attributes = {{"POSITION", 0}};
  return {{"asset", {{"version", "2.0"}}},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", attributes}, {"mode", 5}},
                                       {{"attributes", attributes}, {"mode", 6}},
                                       {{"attributes", attributes}, {"mode", 0}}}}}}},
          {"buffers", {{{"byteLength", buffer.size()}, {"uri", test::dataUri(buffer)}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 60}},
                           {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 20}},
                           {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 80}}}},
          {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 5}, {"type", "VEC3"},
                          {"min", {0, 0, 0}}, {"max", {2, 1, 0}}},
                         {{"bufferView", 1}, {"componentType", 5121}, {"count", 5}, {"type", "VEC4"}},
                         {{"bufferView", 2}, {"componentType", 5126}, {"count", 5}, {"type", "VEC4"}}}}};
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

TEST(Vrm, ExpressionsOfAVrm0AvatarAreListedAndPosableByName) {
  REQUIRE_SAMPLES();
  const MorphAsset godette = loadAsset(test::kSamples / "Godette_VRM/Godette_vrm_v4.vrm");  // .vrm: a GLB
  ASSERT_EQ(godette.expressions.size(), 17u);
  const AssetExpression* blink = nullptr;
  for (const auto& e : godette.expressions) if (e.name == "Blink") blink = &e;
  ASSERT_NE(blink, nullptr);
  ASSERT_EQ(blink->binds.size(), 2u);
  EXPECT_EQ(blink->binds[0].target, 3u);
  EXPECT_EQ(blink->binds[1].target, 4u);
  EXPECT_EQ(blink->binds[0].weight, 1.0f);  // 100 on VRM 0.x's scale
  PoseRequest byExpression, byTargets;
  byExpression.namedWeights = {{"Blink", 0.8f}};
  byTargets.namedWeights = {{"blink_left", 0.8f}, {"blink_right", 0.8f}};
  EXPECT_EQ(resolveMeshWeights(godette, byExpression), resolveMeshWeights(godette, byTargets));
  PoseRequest unknown;
  unknown.namedWeights = {{"Smirk", 1.0f}};
  try {
    resolveMeshWeights(godette, unknown);
    FAIL() << "resolved";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("expressions: Neutral, A, I"));
  }
}

TEST(Vrm, Vrm1ExpressionsBindNodesAndSkipWhatIsMissing) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  nlohmann::json gltf = modesFile(buffer);
  gltf["meshes"][0]["primitives"] = {{{"attributes", {{"POSITION", 0}}}, {"mode", 5}, {"targets", {{{"POSITION", 0}}}}}};
  gltf["meshes"][0]["extras"] = {{"targetNames", {"smile"}}};
  gltf["extensionsUsed"] = {"VRMC_vrm"};
  gltf["extensions"] = {{"VRMC_vrm", {{"specVersion", "1.0"}, {"expressions",
      {{"preset", {{"happy", {{"morphTargetBinds", {{{"node", 0}, {"index", 0}, {"weight", 0.5}}}}}}}},
       {"custom", {{"wink", {{"morphTargetBinds", {{{"node", 0}, {"index", 0}, {"weight", 1.0}}, {{"node", 0}, {"index", 3}, {"weight", 1.0}}}}}}}}}}}}};
  const MorphAsset a = loadGltf(dir.write("avatar.gltf", gltf.dump()));
  ASSERT_EQ(a.expressions.size(), 2u);
  EXPECT_EQ(a.expressions[0].name, "happy");
  EXPECT_EQ(a.expressions[0].binds.size(), 1u);
  EXPECT_EQ(a.expressions[0].binds[0].weight, 0.5f);
  EXPECT_EQ(a.expressions[1].binds.size(), 1u) << "the bind of a target that does not exist is skipped";
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_THAT(a.warnings[0], HasSubstr("expression 'wink' binds mesh 0 target 3"));
  PoseRequest happy;
  happy.namedWeights = {{"happy", 1.0f}, {"wink", 0.25f}};
  EXPECT_EQ(resolveMeshWeights(a, happy).at(0), std::vector<float>{0.75f});
}

// What is not decoded yet is refused with the extension's name, not the parser's complaint about
// the accessors it replaced.
TEST(Compressed, UnsupportedExtensionsAreNamed) {
  REQUIRE_SAMPLES();
  const std::pair<const char*, const char*> files[] = {
      {"BoxMeshopt_glTFTransform/BoxMeshopt.glb", "EXT_meshopt_compression"},
  };
  for (const auto& [file, extension] : files) {
    try {
      loadGltf(test::kSamples / file);
      ADD_FAILURE() << file << " loaded";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(file));
      EXPECT_THAT(e.what(), HasSubstr("requires the glTF extension " + std::string(extension)));
    }
  }
}

// Draco primitives decode (tinygltf with libdraco) to their uncompressed originals, within the
// quantization they declare; the decoded buffers are read through the loader's accessor checks.
TEST(Compressed, DracoFilesDecodeToTheirUncompressedOriginals) {
  REQUIRE_SAMPLES();
  const MorphAsset box = sample("Box_Draco/glTF-Draco/Box.gltf");
  const MorphMesh& b = box.meshes.at(0).primitives.at(0).geometry;
  EXPECT_EQ(b.vertexCount(), 24u);
  EXPECT_EQ(b.indices.size(), 36u);
  for (const glm::vec3& p : b.positions) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::fabs(p[c]), 0.5f, 1e-3f);
  }

  const MorphAsset morph = sample("MorphPrimitivesTest_Draco/glTF-Draco/MorphPrimitivesTest.gltf");
  const MorphAsset plain = sample("MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf");
  const std::size_t moved[2] = {8, 4};
  for (std::size_t p = 0; p < 2; ++p) {
    const MorphMesh& d = morph.meshes.at(0).primitives.at(p).geometry;
    const MorphMesh& u = plain.meshes.at(0).primitives.at(p).geometry;
    ASSERT_EQ(d.vertexCount(), u.vertexCount());
    std::size_t nonZero = 0;
    std::vector<glm::vec3> dp(d.vertexCount(), glm::vec3(0.0f)), up(u.vertexCount(), glm::vec3(0.0f));
    for (const auto& delta : d.targets.at(0).deltas) dp[delta.vertex] = delta.position, nonZero += delta.position != glm::vec3(0.0f);
    for (const auto& delta : u.targets.at(0).deltas) up[delta.vertex] = delta.position;
    EXPECT_EQ(nonZero, moved[p]);
    for (std::size_t v = 0; v < d.vertexCount(); ++v) {
      EXPECT_LT(glm::distance(d.positions[v] + dp[v], u.positions[v] + up[v]), 2e-3f) << "primitive " << p << " vertex " << v;
    }
  }

  const MorphAsset rigged = sample("RiggedSimple_Draco/glTF-Draco/RiggedSimple.gltf");
  const MorphAsset original = sample("RiggedSimple/glTF-Binary/RiggedSimple.glb");
  const AssetPrimitive& r = rigged.meshes.at(0).primitives.at(0);
  EXPECT_EQ(r.geometry.vertexCount(), 160u);
  EXPECT_EQ(r.skin.maxJoint, 1);
  EXPECT_EQ(rigged.skins.at(0).joints.size(), 2u);
  EXPECT_EQ(rigged.animations.at(0).nodeTracks.size(), 3u);
  for (std::size_t v = 0; v < r.geometry.vertexCount(); ++v) {
    double sum = 0;
    for (std::uint32_t k = 0; k < r.skin.influences; ++k) sum += r.skin.weights[v * r.skin.influences + k];
    EXPECT_NEAR(sum, 1.0, 1e-6);
    float nearest = 1e30f;
    for (const glm::vec3& q : original.meshes[0].primitives[0].geometry.positions) nearest = std::min(nearest, glm::distance(q, r.geometry.positions[v]));
    EXPECT_LT(nearest, 0.0035f) << "vertex " << v;
  }
  EXPECT_LT(poseError(rigged, 0, 0.5f), 1e-6);  // and it poses as the spec says
}

// KHR_animation_pointer channels that animate morph weights (which tinygltf 2.7 drops, as they
// have no node) are sampled like weights channels; other pointers are skipped with a warning.
TEST(AnimationPointer, WeightPointersAreSampled) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  nlohmann::json gltf = modesFile(buffer);
  test::appendFloats(buffer, {0, 2, 0, 1});  // 160: times 0 and 2 s, 168: weights 0 and 1
  gltf["buffers"] = {{{"byteLength", buffer.size()}, {"uri", test::dataUri(buffer)}}};
  gltf["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 160}, {"byteLength", 8}});
  gltf["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 168}, {"byteLength", 8}});
  gltf["accessors"].push_back({{"bufferView", 3}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {2}}});
  gltf["accessors"].push_back({{"bufferView", 4}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}});
  gltf["meshes"][0]["primitives"] = {{{"attributes", {{"POSITION", 0}}}, {"mode", 5}, {"targets", {{{"POSITION", 0}}}}}};
  gltf["extensionsUsed"] = {"KHR_animation_pointer"};
  auto pointer = [](const char* p) {
    return nlohmann::json{{"sampler", 0}, {"target", {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", p}}}}}}}};
  };
  gltf["animations"] = {{{"name", "pointed"},
                         {"channels", {pointer("/nodes/0/weights"), pointer("/nodes/0/translation"), pointer("/meshes/7/weights")}},
                         {"samplers", {{{"input", 3}, {"output", 4}}}}}};
  const MorphAsset a = loadGltf(dir.write("pointer.gltf", gltf.dump()));
  ASSERT_EQ(a.animations.size(), 1u);
  ASSERT_EQ(a.animations[0].tracks.size(), 1u);
  EXPECT_EQ(a.animations[0].end, 2.0f);
  EXPECT_EQ(sampleAnimation(a, 0, 1.0f).at(0), std::vector<float>{0.5f});
  ASSERT_EQ(a.warnings.size(), 2u);
  EXPECT_THAT(a.warnings[0], HasSubstr("'/nodes/0/translation'"));
  EXPECT_THAT(a.warnings[1], HasSubstr("mesh 7, which does not exist"));
  // The same weights through /meshes/0/weights: every node that draws mesh 0.
  gltf["animations"][0]["channels"] = {pointer("/meshes/0/weights")};
  EXPECT_EQ(sampleAnimation(loadGltf(dir.write("mesh.gltf", gltf.dump())), 0, 1.5f).at(0), std::vector<float>{0.75f});
}

}  // namespace
}  // namespace sparsemorph
