// Limits before allocation: small files that declare huge data are refused with an Error naming
// the field, before the loader allocates for it; the host budget (LoadOptions::hostBytes) refuses
// assets past it, naming what would have passed it.
#include <cstring>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sparsemorph/assets/load_asset.h>
#include <sparsemorph/error.h>

#include "gltf_builder.h"
#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using nlohmann::json;

// One triangle; `edit` changes the JSON before it is written.
std::filesystem::path triangle(test::TempDir& dir, const std::string& name, const std::function<void(json&)>& edit = {}) {
  std::vector<unsigned char> bytes;
  test::appendFloats(bytes, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  json g = {{"asset", {{"version", "2.0"}}},
            {"buffers", {{{"byteLength", bytes.size()}, {"uri", test::dataUri(bytes)}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteLength", bytes.size()}}}},
            {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
            {"nodes", {{{"mesh", 0}}}}};
  if (edit) edit(g);
  return dir.write(name, g.dump());
}

std::string loadError(const std::filesystem::path& file, const LoadOptions& options = {}) {
  try {
    loadGltf(file, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(LoadLimits, HugeDeclaredCountsAreRefusedNamingTheField) {
  test::TempDir dir;
  EXPECT_THAT(loadError(triangle(dir, "verts.gltf", [](json& g) { g["accessors"][0]["count"] = 1ull << 31; })),
              AllOf(HasSubstr("verts.gltf: accessor 0 (mesh 0 primitive 0 POSITION)"), HasSubstr("2147483648 elements")));
  // 10^6 targets (each naming the one accessor): the mesh limit, named.
  EXPECT_THAT(loadError(triangle(dir, "targets.gltf", [](json& g) {
                g["meshes"][0]["primitives"][0]["targets"] = json::array();
                for (int t = 0; t < 1000000; ++t) g["meshes"][0]["primitives"][0]["targets"].push_back({{"POSITION", 0}});
              })),
              AllOf(HasSubstr("targets.gltf"), HasSubstr("1000000 targets exceed the limit")));
  // Declaring many targets takes JSON; its parsed form is charged before it is parsed.
  EXPECT_THAT(loadError(triangle(dir, "json.gltf", [](json& g) {
                g["meshes"][0]["primitives"][0]["targets"] = json::array();
                for (int t = 0; t < 100000; ++t) g["meshes"][0]["primitives"][0]["targets"].push_back({{"POSITION", 0}});
              }), {.hostBytes = 16ull << 20}),
              AllOf(HasSubstr("json.gltf: the JSON text ("), HasSubstr("bytes) parsed needs")));
  // count x stride past 64 bits: the stride is refused before any product is formed.
  EXPECT_THAT(loadError(triangle(dir, "stride.gltf", [](json& g) { g["bufferViews"][0]["byteStride"] = 1ull << 62; })),
              AllOf(HasSubstr("stride.gltf"), HasSubstr("byteStride"), HasSubstr("4611686018427387904")));
  // An offset near 2^64: offset + size would wrap.
  EXPECT_THAT(loadError(triangle(dir, "offset.gltf", [](json& g) { g["accessors"][0]["byteOffset"] = (1ull << 63) + 5; })),
              AllOf(HasSubstr("offset.gltf"), HasSubstr("of bufferView 0, which has 36")));
  // 2^26 elements of MAT4-sized zeros (no bufferView), under the element limit: 4 GiB if decoded.
  EXPECT_THAT(loadError(triangle(dir, "zeros.gltf",
                                 [](json& g) {
                                   g["accessors"].push_back({{"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                                                             {"sparse", {{"count", 1}, {"indices", {{"bufferView", 0}, {"componentType", 5125}}},
                                                                         {"values", {{"bufferView", 0}}}}}});
                                   g["accessors"][0].erase("bufferView");
                                   g["accessors"][0]["count"] = 60000000;
                                 }),
                        {.hostBytes = 64ull << 20}),
              AllOf(HasSubstr("zeros.gltf: accessor 0"), HasSubstr("(60000000 elements) needs 686.65 MiB"),
                    HasSubstr("host budget of the asset is 64.00 MiB")));
}

// CRC-32 (ISO 3309, as PNG chunks use), bit by bit.
std::uint32_t crc32Of(const std::vector<unsigned char>& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// A PNG header of 65536 x 65536 RGBA in a bufferView: refused by its declared size, never decoded.
TEST(LoadLimits, AHugeTextureIsRefusedByItsHeader) {
  auto chunk = [](const char* type, const std::vector<unsigned char>& body) {
    std::vector<unsigned char> out(4);
    const std::uint32_t n = static_cast<std::uint32_t>(body.size());
    for (int i = 0; i < 4; ++i) out[i] = static_cast<unsigned char>(n >> (24 - 8 * i));
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), body.begin(), body.end());
    std::vector<unsigned char> typed(type, type + 4);
    typed.insert(typed.end(), body.begin(), body.end());
    const std::uint32_t crc = crc32Of(typed);
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(crc >> (24 - 8 * i)));
    return out;
  };
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const std::vector<unsigned char> ihdr = {0, 1, 0, 0, 0, 1, 0, 0, 8, 6, 0, 0, 0};  // 65536 x 65536, RGBA8
  // IDAT: a zlib stream of one empty final stored block (the rows are never read).
  const std::vector<unsigned char> idat = {0x78, 0x01, 0x01, 0x00, 0x00, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x01};
  for (const auto& c : {chunk("IHDR", ihdr), chunk("IDAT", idat), chunk("IEND", {})}) png.insert(png.end(), c.begin(), c.end());
  test::TempDir dir;
  const auto file = triangle(dir, "texture.gltf", [&](json& g) {
    g["buffers"].push_back({{"byteLength", png.size()}, {"uri", test::dataUri(png)}});
    g["bufferViews"].push_back({{"buffer", 1}, {"byteLength", png.size()}});
    g["images"] = {{{"bufferView", 1}, {"mimeType", "image/png"}}};
    g["textures"] = {{{"source", 0}}};
  });
  const MorphAsset a = loadGltf(file);
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_THAT(a.textures[0].error, AllOf(HasSubstr("texture 0 (image 0)"), HasSubstr("65536 x 65536")));
  EXPECT_TRUE(a.textures[0].rgba.empty());
}

TEST(LoadLimits, TheHostBudgetRefusesWhatWouldPassItNamingIt) {
  test::TempDir dir;
  const auto file = triangle(dir, "small.gltf");
  EXPECT_NO_THROW(loadGltf(file));
  EXPECT_THAT(loadError(file, {.hostBytes = 100}), AllOf(HasSubstr("small.gltf: the file small.gltf needs"),
                                                          HasSubstr("host budget of the asset is 100 bytes")));
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto base = dir.write("base.obj", obj);
  const std::vector<std::filesystem::path> targets = {dir.write("lift.obj", obj)};
  EXPECT_NO_THROW(loadObjTargetSet(base, targets));
  try {
    loadObjTargetSet(base, targets, {.hostBytes = 100});
    ADD_FAILURE() << "loaded within 100 bytes";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("base.obj: the OBJ file lift.obj needs 64 bytes"), HasSubstr("64 bytes already used")));
  }
}

// Targets written as sparse accessors without a bufferView (zeros but for the listed vertices, as
// exporters write them) are read straight into sparse deltas: only their listed elements are
// decoded and charged. 1,000 targets of 4 moved vertices on a 21,000-vertex base take well under
// a 16 MiB budget; expanded to the vertex count they would charge 2 x 1,000 x 21,000 x 12 bytes
// (504 MB), as the loader did before.
TEST(LoadLimits, SparseTargetsAreReadWithoutExpandingThemToTheVertexCount) {
  test::TempDir dir;
  constexpr int kVertices = 21000, kTargets = 1000;
  std::vector<unsigned char> bytes;
  for (int v = 0; v < kVertices; ++v) {
    const float x = float(v % 3 == 1), y = float(v % 3 == 2), z = float(v / 3) * 0.01f;
    test::appendFloats(bytes, {x, y, z});
  }
  const std::size_t basePositions = bytes.size();
  for (int v = 0; v < kVertices; ++v) test::appendFloats(bytes, {0, 0, 1});
  for (const std::uint32_t index : {5u, 700u, 12000u, 20999u}) {
    bytes.resize(bytes.size() + 4);
    std::memcpy(bytes.data() + bytes.size() - 4, &index, 4);
  }
  test::appendFloats(bytes, {0.5f, 0, 0, 0, 0.25f, 0, 0, 0, -1, 1, 1, 1});
  json targets = json::array();
  json accessors = {{{"bufferView", 0}, {"componentType", 5126}, {"count", kVertices}, {"type", "VEC3"}},
                    {{"bufferView", 3}, {"componentType", 5126}, {"count", kVertices}, {"type", "VEC3"}}};
  const json sparse = {{"count", 4}, {"indices", {{"bufferView", 1}, {"componentType", 5125}}},
                       {"values", {{"bufferView", 2}}}};
  for (int t = 0; t < kTargets; ++t) {
    accessors.push_back({{"componentType", 5126}, {"count", kVertices}, {"type", "VEC3"}, {"sparse", sparse}});
    targets.push_back({{"POSITION", accessors.size() - 1}, {"NORMAL", accessors.size() - 1}});
  }
  const json g = {{"asset", {{"version", "2.0"}}},
                  {"buffers", {{{"byteLength", bytes.size()}, {"uri", "many.bin"}}}},
                  {"bufferViews", {{{"buffer", 0}, {"byteLength", basePositions}},
                                   {{"buffer", 0}, {"byteOffset", 2 * basePositions}, {"byteLength", 16}},
                                   {{"buffer", 0}, {"byteOffset", 2 * basePositions + 16}, {"byteLength", 48}},
                                   {{"buffer", 0}, {"byteOffset", basePositions}, {"byteLength", basePositions}}}},
                  {"accessors", accessors},
                  {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"targets", targets}}}}}}},
                  {"nodes", {{{"mesh", 0}}}}};
  dir.write("many.bin", std::string(bytes.begin(), bytes.end()));  // read once, through the loader's budget
  const MorphAsset asset = loadGltf(dir.write("many.gltf", g.dump()), {.hostBytes = 16ull << 20});
  const MorphMesh& mesh = asset.meshes.at(0).primitives.at(0).geometry;
  ASSERT_EQ(mesh.targetCount(), std::uint32_t(kTargets));
  for (const MorphTarget& target : mesh.targets) {
    ASSERT_EQ(target.deltas.size(), 4u);
    EXPECT_EQ(target.deltas[1].vertex, 700u);
    EXPECT_EQ(target.deltas[1].position, glm::vec3(0, 0.25f, 0));
    EXPECT_EQ(target.deltas[3].normal, glm::vec3(1, 1, 1));
  }
}

TEST(LoadLimits, ExtensionsOnlyUsedAreIgnoredWithAWarningRequiredOnesRefused) {
  test::TempDir dir;
  const MorphAsset used = loadGltf(triangle(dir, "used.gltf", [](json& g) {
    g["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_mesh_quantization"};
  }));
  ASSERT_EQ(used.warnings.size(), 1u);
  EXPECT_THAT(used.warnings[0], AllOf(HasSubstr("used.gltf: uses the glTF extension KHR_materials_emissive_strength"),
                                      HasSubstr("ignores")));
  EXPECT_THAT(loadError(triangle(dir, "required.gltf", [](json& g) {
                g["extensionsUsed"] = {"KHR_texture_basisu"};
                g["extensionsRequired"] = {"KHR_texture_basisu"};
              })),
              HasSubstr("required.gltf: requires the glTF extension KHR_texture_basisu"));
}

}  // namespace
}  // namespace sparsemorph
