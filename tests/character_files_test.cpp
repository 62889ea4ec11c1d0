// Character files beyond the skin: VRM expressions, compressed geometry (Draco, meshopt),
// animation pointers, and the errors for what is not read.
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/assets/load_asset.h>
#include <sparsemorph/error.h>
#include <sparsemorph/scene/posed_scene.h>

#include "skin_reference.h"
#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;
using test::modesFile;
using test::poseError;
using test::sample;

void expectLoadError(const std::filesystem::path& file, const std::string& message) {
  try {
    loadGltf(file);
    ADD_FAILURE() << file << " loaded";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(message));
  }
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
    EXPECT_THAT(e.what(), HasSubstr("no target named 'Smirk'"));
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

// A required extension we do not read is refused with its name, not the parser's complaint about
// the accessors it replaced.
TEST(Compressed, UnsupportedRequiredExtensionsAreNamed) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  nlohmann::json gltf = modesFile(buffer);
  gltf["extensionsUsed"] = {"EXT_made_up"};
  gltf["extensionsRequired"] = {"EXT_made_up"};
  expectLoadError(dir.write("future.gltf", gltf.dump()), "future.gltf: requires the glTF extension EXT_made_up");
}

// EXT_meshopt_compression views decode (libmeshoptimizer) before tinygltf parses the file, whose
// fallback buffer it would refuse; KHR_mesh_quantization and the node transform dequantize.
TEST(Compressed, MeshoptFilesDecode) {
  REQUIRE_SAMPLES();
  const MorphAsset box = sample("BoxMeshopt_glTFTransform/BoxMeshopt.glb");
  const MorphMesh& b = box.meshes.at(0).primitives.at(0).geometry;
  EXPECT_EQ(b.vertexCount(), 24u);
  EXPECT_EQ(b.indices.size(), 36u);
  const glm::mat4 world = box.nodes.at(0).world;
  for (std::size_t v = 0; v < b.vertexCount(); ++v) {
    const glm::vec3 p = glm::vec3(world * glm::vec4(b.positions[v], 1.0f));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::fabs(p[c]), 0.5f, 1e-3f) << "vertex " << v;
    EXPECT_NEAR(glm::length(b.normals[v]), 1.0f, 1e-2f);
  }
}

TEST(Compressed, AMeshoptViewPastItsBufferIsAnErrorNamingTheView) {
  test::TempDir dir;
  std::vector<unsigned char> buffer;
  nlohmann::json gltf = modesFile(buffer);
  gltf["extensionsUsed"] = {"EXT_meshopt_compression"};
  gltf["extensionsRequired"] = {"EXT_meshopt_compression"};
  gltf["bufferViews"][0]["extensions"] = {{"EXT_meshopt_compression",
      {{"buffer", 0}, {"byteOffset", 100}, {"byteLength", 4000}, {"byteStride", 12}, {"count", 5}, {"mode", "ATTRIBUTES"}}}};
  expectLoadError(dir.write("short.gltf", gltf.dump()), "short.gltf: bufferView 0 (EXT_meshopt_compression) reads bytes 100 to 4100");
  gltf["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 40;  // in range, not meshopt data
  EXPECT_THROW(loadGltf(dir.write("garbage.gltf", gltf.dump())), Error);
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

// Damaged Draco data is an error naming the file, never a crash: every byte of Box's Draco stream
// flipped in turn, and the stream cut short.
TEST(Compressed, DamagedDracoDataIsAnErrorNotACrash) {
  REQUIRE_SAMPLES();
  test::TempDir dir;
  const std::filesystem::path from = test::kSamples / "Box_Draco/glTF-Draco";
  std::ifstream gltfIn(from / "Box.gltf"), binIn(from / "Box.bin", std::ios::binary);
  const std::string gltf{std::istreambuf_iterator<char>(gltfIn), std::istreambuf_iterator<char>()};
  const std::string bin{std::istreambuf_iterator<char>(binIn), std::istreambuf_iterator<char>()};
  ASSERT_EQ(bin.size(), 120u);
  const auto path = dir.write("Box.gltf", gltf);
  std::size_t refused = 0;
  for (std::size_t at = 0; at < 118; ++at) {
    std::string damaged = bin;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5A);
    dir.write("Box.bin", damaged);
    try {
      const MorphAsset a = loadGltf(path);  // a flip may still decode to some valid mesh: it must be one
      validate(a.meshes.at(0).primitives.at(0).geometry);
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("Box.gltf"));
      ++refused;
    }
  }
  EXPECT_GT(refused, 10u);
  dir.write("Box.bin", bin.substr(0, 60));
  EXPECT_THROW(loadGltf(path), Error);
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
