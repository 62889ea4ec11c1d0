// A corpus of glTF files made here, by mutating one small valid file: every legal accessor form
// we must read, and every kind of bad input, each an error that names the file and the object.
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/error.h>
#include <sparsemorph/assets/load_asset.h>

#include "gltf_builder.h"
#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using json = nlohmann::json;

// One triangle, one target ("lift"), a LINEAR weights animation, plus spare accessors for the
// legal forms tests switch in. Buffer layout (bytes):
//   0 positions | 36 normals | 72 target deltas | 108 indices (u16) | 116 times | 124 values
//   132 bad sparse index (7) | 136 normalized shorts, stride 8 | 160 sparse index (1) | 164 sparse value
struct Corpus {
  std::vector<unsigned char> buffer;
  json gltf;

  Corpus() {
    auto putFloats = [&](std::initializer_list<float> values) { test::appendFloats(buffer, values); };
    auto putU16 = [&](std::initializer_list<std::uint16_t> values) {
      for (std::uint16_t v : values) buffer.insert(buffer.end(), {static_cast<unsigned char>(v & 0xFF), static_cast<unsigned char>(v >> 8)});
    };
    putFloats({0, 0, 0, 1, 0, 0, 0, 1, 0});
    putFloats({0, 0, 1, 0, 0, 1, 0, 0, 1});
    putFloats({0, 0, 0.1f, 0, 0, 0.2f, 0, 0, 0.3f});
    putU16({0, 1, 2, 0});
    putFloats({0, 1});
    putFloats({0, 1});
    putU16({7, 0});
    for (auto e : {std::array<std::int16_t, 3>{32767, 0, 0}, {0, -32767, 0}, {0, 0, 16384}}) {
      for (std::int16_t v : e) putU16({static_cast<std::uint16_t>(v)});
      putU16({0});
    }
    putU16({1, 0});
    putFloats({0, 0, -1});
    buffer.insert(buffer.end(), {0, 255, 0, 0});  // 176: normalized UNSIGNED_BYTE weights 0 and 1
    gltf = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes",
         {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 3}, {"targets", {{{"POSITION", 2}}}}}}},
           {"weights", {0.5}},
           {"extras", {{"targetNames", {"lift"}}}}}}},
        {"animations",
         {{{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}},
           {"samplers", {{{"input", 4}, {"output", 5}, {"interpolation", "LINEAR"}}}}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
          {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 36}},
          {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 36}},
          {{"buffer", 0}, {"byteOffset", 108}, {"byteLength", 6}},
          {{"buffer", 0}, {"byteOffset", 116}, {"byteLength", 8}},
          {{"buffer", 0}, {"byteOffset", 124}, {"byteLength", 8}},
          {{"buffer", 0}, {"byteOffset", 132}, {"byteLength", 2}},
          {{"buffer", 0}, {"byteOffset", 136}, {"byteLength", 24}, {"byteStride", 8}},
          {{"buffer", 0}, {"byteOffset", 160}, {"byteLength", 2}},
          {{"buffer", 0}, {"byteOffset", 164}, {"byteLength", 12}},
          {{"buffer", 0}, {"byteOffset", 176}, {"byteLength", 2}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
          {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
          {{"bufferView", 3}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}},
          {{"bufferView", 4}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}},
          {{"bufferView", 5}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
          // 6: KHR_mesh_quantization style normalized SHORT deltas in a strided view
          {{"bufferView", 7}, {"componentType", 5122}, {"normalized", true}, {"count", 3}, {"type", "VEC3"}},
          // 7: dense deltas with one sparse override (element 1 -> (0, 0, -1))
          {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
           {"sparse", {{"count", 1}, {"indices", {{"bufferView", 8}, {"componentType", 5123}}}, {"values", {{"bufferView", 9}}}}}},
          // 8: animation output as normalized UNSIGNED_BYTE
          {{"bufferView", 10}, {"componentType", 5121}, {"normalized", true}, {"count", 2}, {"type", "SCALAR"}},
          // 9: the shorts of accessor 6, unnormalized (KHR_mesh_quantization allows it for deltas)
          {{"bufferView", 7}, {"componentType", 5122}, {"count", 3}, {"type", "VEC3"}}}},
    };
  }

  std::filesystem::path write(const test::TempDir& dir, const std::string& name) {
    if (!gltf.contains("buffers")) {
      gltf["buffers"] = {{{"byteLength", buffer.size()}, {"uri", test::dataUri(buffer)}}};
    }
    return dir.write(name + ".gltf", gltf.dump());
  }
  void setFloat(std::size_t offset, float value) { std::memcpy(buffer.data() + offset, &value, 4); }
  json& targetPosition() { return gltf["meshes"][0]["primitives"][0]["targets"][0]["POSITION"]; }
};

TEST(GltfCorpus, TheValidFileLoads) {
  test::TempDir dir;
  Corpus c;
  const MorphAsset a = loadGltf(c.write(dir, "valid"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  ASSERT_EQ(g.targetCount(), 1u);
  EXPECT_EQ(g.targets[0].name, "lift");
  ASSERT_EQ(g.targets[0].deltas.size(), 3u);
  EXPECT_EQ(g.targets[0].deltas[2].position, glm::vec3(0, 0, 0.3f));
  EXPECT_EQ(a.nodes.at(0).weights, (std::vector<float>{0.5f}));
  EXPECT_NEAR(sampleWeights(a.animations.at(0).tracks.at(0), 0.25f)[0], 0.25f, 1e-6f);
}

TEST(GltfCorpus, NormalizedShortDeltasInAStridedView) {
  test::TempDir dir;
  Corpus c;
  c.targetPosition() = 6;
  const MorphAsset a = loadGltf(c.write(dir, "quantized"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  ASSERT_EQ(g.targets.at(0).deltas.size(), 3u);
  EXPECT_EQ(g.targets[0].deltas[0].position, glm::vec3(1, 0, 0));
  EXPECT_EQ(g.targets[0].deltas[1].position, glm::vec3(0, -1, 0));
  EXPECT_FLOAT_EQ(g.targets[0].deltas[2].position.z, 16384.0f / 32767.0f);
}

TEST(GltfCorpus, UnnormalizedShortDeltas) {
  test::TempDir dir;
  Corpus c;
  c.targetPosition() = 9;
  const MorphAsset a = loadGltf(c.write(dir, "unnormalized"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  ASSERT_EQ(g.targets.at(0).deltas.size(), 3u);
  EXPECT_EQ(g.targets[0].deltas[0].position, glm::vec3(32767, 0, 0));
  EXPECT_EQ(g.targets[0].deltas[1].position, glm::vec3(0, -32767, 0));
  EXPECT_EQ(g.targets[0].deltas[2].position, glm::vec3(0, 0, 16384));
}

TEST(GltfCorpus, SparseAccessorOverABufferView) {
  test::TempDir dir;
  Corpus c;
  c.targetPosition() = 7;
  const MorphAsset a = loadGltf(c.write(dir, "sparse"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  ASSERT_EQ(g.targets.at(0).deltas.size(), 3u);
  EXPECT_EQ(g.targets[0].deltas[0].position, glm::vec3(0, 0, 0.1f));
  EXPECT_EQ(g.targets[0].deltas[1].position, glm::vec3(0, 0, -1));
  EXPECT_EQ(g.targets[0].deltas[2].position, glm::vec3(0, 0, 0.3f));
}

TEST(GltfCorpus, MissingNormalsAreComputedAndTargetNormalDeltasDerived) {
  test::TempDir dir;
  Corpus c;
  c.gltf["meshes"][0]["primitives"][0]["attributes"].erase("NORMAL");
  const MorphAsset a = loadGltf(c.write(dir, "no_normals"));
  const AssetPrimitive& p = a.meshes.at(0).primitives.at(0);
  EXPECT_TRUE(p.normalsComputed);
  EXPECT_NEAR(p.geometry.normals[0].z, 1.0f, 1e-6f);
  EXPECT_EQ(p.normalDeltasDerived, (std::vector<std::uint8_t>{1}));
  // The lifted triangle tilts: its normal changes.
  EXPECT_NE(p.geometry.targets[0].deltas[0].normal, glm::vec3(0.0f));
}

TEST(GltfCorpus, MaterialsSayWhetherFacesAreDoubleSided) {
  test::TempDir dir;
  Corpus c;
  EXPECT_FALSE(loadGltf(c.write(dir, "no_material")).meshes[0].primitives[0].doubleSided) << "glTF's default material";
  c.gltf["materials"] = {{{"doubleSided", true}}};
  c.gltf["meshes"][0]["primitives"][0]["material"] = 0;
  EXPECT_TRUE(loadGltf(c.write(dir, "double_sided")).meshes[0].primitives[0].doubleSided);
  c.gltf["materials"] = {{{"doubleSided", false}}};
  EXPECT_FALSE(loadGltf(c.write(dir, "single_sided")).meshes[0].primitives[0].doubleSided);
}

TEST(GltfCorpus, MissingTextureKeepsAnErrorButTheGeometryLoads) {
  test::TempDir dir;
  Corpus c;
  c.gltf["images"] = {{{"uri", "missing_albedo.png"}}};
  c.gltf["textures"] = {{{"source", 0}}};
  c.gltf["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"baseColorFactor", {0.5, 0.5, 0.5, 1}}}}}};
  c.gltf["meshes"][0]["primitives"][0]["material"] = 0;
  const MorphAsset a = loadGltf(c.write(dir, "missing_texture"));
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_THAT(a.textures[0].error, HasSubstr("missing_texture.gltf: texture 0 (image 0) cannot be read"));
  EXPECT_EQ(a.meshes[0].primitives[0].baseColorTexture, 0);
  EXPECT_EQ(a.meshes[0].primitives[0].baseColor, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
}

TEST(GltfCorpus, NodeTransformsAndHierarchy) {
  test::TempDir dir;
  Corpus c;
  // Node 1 (translated, scaled) is the parent of node 0 (rotated 90 degrees about z); a second
  // root, node 2, draws the mesh through a matrix.
  c.gltf["nodes"] = {{{"mesh", 0}, {"rotation", {0.0, 0.0, 0.70710678, 0.70710678}}},
                     {{"children", {0}}, {"translation", {1.0, 2.0, 3.0}}, {"scale", {2.0, 2.0, 2.0}}},
                     {{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}, {"weights", {0.25}}}};
  c.gltf["scenes"][0]["nodes"] = {1, 2};
  c.gltf["animations"][0]["channels"][0]["target"]["node"] = 0;
  const MorphAsset a = loadGltf(c.write(dir, "nodes"));
  ASSERT_EQ(a.nodes.size(), 2u);
  EXPECT_EQ(a.nodes[0].node, 0u);
  // (1, 0, 0) -> rotate -> (0, 1, 0) -> scale 2 -> (0, 2, 0) -> translate -> (1, 4, 3)
  const glm::vec4 p = a.nodes[0].world * glm::vec4(1, 0, 0, 1);
  EXPECT_NEAR(p.x, 1.0f, 1e-5f);
  EXPECT_NEAR(p.y, 4.0f, 1e-5f);
  EXPECT_NEAR(p.z, 3.0f, 1e-5f);
  EXPECT_EQ(a.nodes[0].weights, (std::vector<float>{0.5f}));   // mesh.weights
  EXPECT_EQ(a.nodes[1].weights, (std::vector<float>{0.25f}));  // node.weights win
  EXPECT_EQ(glm::vec3(a.nodes[1].world[3]), glm::vec3(5, 6, 7));
}

TEST(GltfCorpus, NonIndexedPrimitive) {
  test::TempDir dir;
  Corpus c;
  c.gltf["meshes"][0]["primitives"][0].erase("indices");
  const MorphAsset a = loadGltf(c.write(dir, "non_indexed"));
  EXPECT_TRUE(a.meshes[0].primitives[0].geometry.indices.empty());
  EXPECT_EQ(a.meshes[0].primitives[0].geometry.vertexCount(), 3u);
}

TEST(GltfCorpus, NormalizedAnimationOutputAndStepInterpolation) {
  test::TempDir dir;
  Corpus c;
  c.gltf["animations"][0]["samplers"][0]["output"] = 8;
  const MorphAsset linear = loadGltf(c.write(dir, "normalized_output"));
  EXPECT_FLOAT_EQ(sampleWeights(linear.animations[0].tracks[0], 1.0f)[0], 1.0f);  // 255 -> 1
  EXPECT_FLOAT_EQ(sampleWeights(linear.animations[0].tracks[0], 0.5f)[0], 0.5f);
  c.gltf["animations"][0]["samplers"][0]["interpolation"] = "STEP";
  const MorphAsset step = loadGltf(c.write(dir, "step"));
  EXPECT_EQ(step.animations[0].tracks[0].interpolation, Interpolation::Step);
  EXPECT_FLOAT_EQ(sampleWeights(step.animations[0].tracks[0], 0.99f)[0], 0.0f);
  EXPECT_FLOAT_EQ(sampleWeights(step.animations[0].tracks[0], 1.0f)[0], 1.0f);
}

struct BadCase {
  const char* name;
  std::function<void(Corpus&)> mutate;
  std::vector<const char*> message;
  const char* rawText = nullptr;  // written as is instead of the corpus
  const char* extension = ".gltf";
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadGltf : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadGltf, IsAClearErrorNamingTheFile) {
  test::TempDir dir;
  const BadCase& bad = GetParam();
  std::filesystem::path file;
  if (bad.rawText) {
    file = dir.write(std::string(bad.name) + bad.extension, bad.rawText);
  } else {
    Corpus c;
    bad.mutate(c);
    file = c.write(dir, bad.name);
  }
  try {
    loadGltf(file);
    FAIL() << "loaded without an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr(file.string()));
    for (const char* part : bad.message) EXPECT_THAT(message, HasSubstr(part));
  }
}

const BadCase kBadCases[] = {
    {"json_syntax_error", nullptr, {"not a valid glTF file"}, "{ \"asset\": { \"version\": \"2.0\" "},
    {"truncated_glb", nullptr, {"not a valid glTF file"}, "glTF\x02\0\0\0\xff\0\0\0", ".glb"},
    {"wrong_magic_glb", nullptr, {"not a valid glTF file"}, "gLTF\x02\0\0\0\x0c\0\0\0", ".glb"},
    {"accessor_past_buffer_view", [](Corpus& c) { c.gltf["accessors"][2]["byteOffset"] = 12; },
     {"accessor 2 (mesh 0 primitive 0 target 0 POSITION)", "reads bytes 12 to 48 of bufferView 2, which has 36"}},
    {"buffer_view_past_buffer", [](Corpus& c) { c.gltf["bufferViews"][2]["byteLength"] = 400; },
     {"bufferView 2"}},
    {"sparse_index_past_count",
     [](Corpus& c) {
       c.targetPosition() = 7;
       c.gltf["accessors"][7]["sparse"]["indices"]["bufferView"] = 6;
     },
     {"accessor 7 (mesh 0 primitive 0 target 0 POSITION)", "sparse index 0 is 7, past the 3 elements"}},
    {"missing_buffer", [](Corpus& c) { c.gltf["buffers"] = {{{"byteLength", 180}, {"uri", "missing.bin"}}}; },
     {"not a valid glTF file"}},
    {"nan_delta", [](Corpus& c) { c.setFloat(72 + 12, std::numeric_limits<float>::quiet_NaN()); },
     {"accessor 2 (mesh 0 primitive 0 target 0 POSITION)", "element 1 component 0 is nan"}},
    {"inf_position", [](Corpus& c) { c.setFloat(4, std::numeric_limits<float>::infinity()); },
     {"accessor 0 (mesh 0 primitive 0 POSITION)", "element 0 component 1 is inf"}},
    {"targets_differ_between_primitives",
     [](Corpus& c) {
       json second = c.gltf["meshes"][0]["primitives"][0];
       second.erase("targets");
       c.gltf["meshes"][0]["primitives"].push_back(second);
     },
     {"mesh 0 primitive 1 has 0 targets but primitive 0 has 1"}},
    {"unsupported_component_type", [](Corpus& c) { c.gltf["accessors"][2]["componentType"] = 5125; },
     {"accessor 2 (mesh 0 primitive 0 target 0 POSITION)", "unsupported component type 5125"}},
    {"target_vertex_count_differs", [](Corpus& c) { c.gltf["accessors"][2]["count"] = 2; },
     {"accessor 2 (mesh 0 primitive 0 target 0 POSITION) has 2 elements but the primitive has 3 vertices"}},
    {"accessor_does_not_exist", [](Corpus& c) { c.targetPosition() = 42; },
     {"accessor 42 (mesh 0 primitive 0 target 0 POSITION) does not exist"}},
    {"byte_stride_too_small", [](Corpus& c) { c.gltf["bufferViews"][2]["byteStride"] = 8; },
     {"accessor 2", "byteStride 8 is smaller than an element (12 bytes)"}},
    {"index_out_of_range", [](Corpus& c) { c.buffer[110] = 5; },
     {"accessor 3 (mesh 0 primitive 0 indices) holds index 5 but the primitive has 3 vertices"}},
    {"node_weights_count", [](Corpus& c) { c.gltf["nodes"][0]["weights"] = {1.0, 2.0}; },
     {"node 0 has 2 weights but mesh 0 has 1 targets"}},
    {"mesh_weights_count", [](Corpus& c) { c.gltf["meshes"][0]["weights"] = {1.0, 2.0, 3.0}; },
     {"mesh 0 has 3 default weights but 1 targets"}},
    {"animation_output_count", [](Corpus& c) { c.gltf["accessors"][5]["count"] = 1; },
     {"accessor 5 (animation 0", "has 1 values; 2 keyframes x 1 expected"}},
    {"animation_times_decrease", [](Corpus& c) { c.setFloat(116 + 4, -1.0f); },
     {"keyframe times must strictly increase"}},
    {"absurd_count", [](Corpus& c) { c.gltf["accessors"][0]["count"] = 4000000000u; },
     {"accessor 0 (mesh 0 primitive 0 POSITION) claims 4000000000 elements"}},
    {"missing_position", [](Corpus& c) { c.gltf["meshes"][0]["primitives"][0]["attributes"].erase("POSITION"); },
     {"mesh 0 primitive 0 has no POSITION attribute"}},
    {"wrong_accessor_type", [](Corpus& c) { c.gltf["accessors"][2]["type"] = "VEC2"; },
     {"accessor 2 (mesh 0 primitive 0 target 0 POSITION) has type VEC2, expected VEC3"}},
    // The glTF-Validator's error classes that touch what we read (docs/limits.md, "What the loader
    // refuses"), each named after the validator's code.
    {"validator_animation_input_negative", [](Corpus& c) { c.setFloat(116, -0.5f); },  // ACCESSOR_ANIMATION_INPUT_NEGATIVE
     {"accessor 4 (animation 0", "keyframe time 0 is -0.500000; glTF times are never negative"}},
    {"validator_animation_input_not_increasing", [](Corpus& c) { c.setFloat(116 + 4, 0.0f); },  // ..._INPUT_NON_INCREASING
     {"keyframe times must strictly increase"}},
    {"validator_morph_target_no_base_attribute",  // MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR
     [](Corpus& c) { c.gltf["meshes"][0]["primitives"][0]["targets"][0]["TANGENT"] = 2; },
     {"mesh 0 primitive 0 target 0 has TANGENT but the primitive has no TANGENT"}},
    {"validator_morph_target_normal_no_base",
     [](Corpus& c) {
       c.gltf["meshes"][0]["primitives"][0]["attributes"].erase("NORMAL");
       c.gltf["meshes"][0]["primitives"][0]["targets"][0]["NORMAL"] = 2;
     },
     {"target 0 has NORMAL but the primitive has no NORMAL"}},
    {"validator_buffer_view_invalid_byte_stride", [](Corpus& c) { c.gltf["bufferViews"][0]["byteStride"] = 6; },
     {"byteStride"}},  // BUFFER_VIEW_INVALID_BYTE_STRIDE (tinygltf refuses it while parsing)
    {"validator_unresolved_scene", [](Corpus& c) { c.gltf["scene"] = 3; },  // UNRESOLVED_REFERENCE
     {"scene 3 is the one shown but does not exist"}},
};

INSTANTIATE_TEST_SUITE_P(Corpus, BadGltf, ::testing::ValuesIn(kBadCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(GltfCorpus, MissingFile) {
  EXPECT_THAT([] { loadGltf("/nonexistent/head.glb"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent/head.glb: cannot open")));
}

}  // namespace
}  // namespace sparsemorph
