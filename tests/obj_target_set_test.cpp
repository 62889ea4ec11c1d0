// OBJ target sets: parsing, triangulation, seams, computed normals, and every error naming the file.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/assets/load_asset.h>

#include "temp_dir.h"

namespace sparsemorph {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// Two quads side by side in the z=0 plane. The middle edge (v 2, 3) carries different uvs on
// each side: a seam, so those two positions become two vertices each.
const char* kBase =
    "# base\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0\nvt 0.5 1\n"
    "f 1/1 2/2 3/3 4/4\n"
    "f 2/5 5/2 6/3 3/6\n";

std::string shape(float liftV3) {
  return "v 0 0 0\nv 1 0 0\nv 1 1 " + std::to_string(liftV3) + "\nv 0 1 0\nv 2 0 0\nv 2 1 0\n";
}

TEST(ObjTargetSet, SeamsTriangulationAndSharedDeltas) {
  test::TempDir dir;
  const auto base = dir.write("head.obj", kBase);
  const auto lift = dir.write("targets/lift.obj", shape(0.5f));
  const MorphAsset a = loadObjTargetSet(base, std::vector<std::filesystem::path>{lift});
  const AssetPrimitive& p = a.meshes.at(0).primitives.at(0);
  const MorphMesh& g = p.geometry;
  EXPECT_EQ(g.indices.size(), 12u);   // two quads, four triangles
  EXPECT_EQ(g.vertexCount(), 8u);     // 6 positions, 2 of them split at the seam
  EXPECT_EQ(p.sourcePositionCount, 6u);
  EXPECT_TRUE(p.normalsComputed);
  for (const auto& n : g.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  ASSERT_EQ(g.targetCount(), 1u);
  EXPECT_EQ(g.targets[0].name, "lift");
  // Both vertices made from v 3 move, by the same delta.
  int moved = 0;
  for (const auto& d : g.targets[0].deltas) {
    if (d.position != glm::vec3(0.0f)) {
      EXPECT_EQ(p.sourcePositions[d.vertex], 2u);
      EXPECT_EQ(d.position, glm::vec3(0, 0, 0.5f));
      ++moved;
    }
  }
  EXPECT_EQ(moved, 2);
  EXPECT_EQ(p.normalDeltasDerived, (std::vector<std::uint8_t>{1}));
  // Normals of vertices around the lifted one change: derived normal deltas exist.
  bool normalDelta = false;
  for (const auto& d : g.targets[0].deltas) normalDelta = normalDelta || d.normal != glm::vec3(0.0f);
  EXPECT_TRUE(normalDelta);
}

TEST(ObjTargetSet, DirectoryOfTargetsInNameOrderSkipsTheBase) {
  test::TempDir dir;
  const auto base = dir.write("set/base.obj", kBase);
  dir.write("set/b_smile.obj", shape(0.1f));
  dir.write("set/a_blink.obj", shape(0.2f));
  dir.write("set/notes.txt", "not a target");
  const MorphAsset a = loadObjTargetSet(base, dir.path() / "set");
  EXPECT_EQ(a.meshes.at(0).targetNames, (std::vector<std::string>{"a_blink", "b_smile"}));
  const MorphAsset same = loadAsset(base, std::vector<std::filesystem::path>{dir.path() / "set"});
  EXPECT_EQ(same.meshes.at(0).targetNames, a.meshes[0].targetNames);
}

TEST(ObjTargetSet, TargetWithAnotherVertexCountNamesFileAndCounts) {
  test::TempDir dir;
  const auto base = dir.write("base.obj", kBase);
  const auto bad = dir.write("jaw.obj", "v 0 0 0\nv 1 0 0\n");
  EXPECT_THAT([&] { loadObjTargetSet(base, std::vector<std::filesystem::path>{bad}); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("jaw.obj"), HasSubstr("has 2 vertices"),
                                                    HasSubstr("base.obj has 6"))));
}

TEST(ObjTargetSet, UnusedVerticesArePreserved) {
  test::TempDir dir;
  const auto base = dir.write("base.obj", std::string(kBase) + "v 9 9 9\n");
  const MorphAsset a = loadObjTargetSet(base, std::vector<std::filesystem::path>{});
  EXPECT_EQ(a.meshes[0].primitives[0].sourcePositionCount, 7u);
  EXPECT_EQ(a.meshes[0].primitives[0].geometry.vertexCount(), 9u);
}

struct BadObj {
  const char* name;
  const char* text;
  const char* message;
};

class BadObjFile : public ::testing::TestWithParam<BadObj> {};

TEST_P(BadObjFile, IsAnErrorNamingFileAndLine) {
  test::TempDir dir;
  const auto file = dir.write(std::string(GetParam().name) + ".obj", GetParam().text);
  EXPECT_THAT([&] { loadObjTargetSet(file, std::vector<std::filesystem::path>{}); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr(file.string()), HasSubstr(GetParam().message))));
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadObjFile,
    ::testing::Values(BadObj{"short_vertex", "v 1 2\n", ":1: a 'v' line needs x y z"},
                      BadObj{"not_a_number", "v 1 two 3\n", ":1: 'two' is not a number"},
                      BadObj{"nan", "v 0 0 0\nv nan 0 0\n", ":2: value nan is NaN"},
                      BadObj{"index_out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: vertex index 4 is out of range"},
                      BadObj{"zero_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: bad vertex index '0'"},
                      BadObj{"two_corner_face", "v 0 0 0\nv 1 0 0\nf 1 2\n", ":3: a face needs at least 3"},
                      BadObj{"normal_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", ":4: normal index 1 is out of range"},
                      BadObj{"empty", "# nothing\n", "no vertices"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ObjTargetSet, MissingFileIsAClearError) {
  EXPECT_THAT([] { loadObjTargetSet("/nonexistent/base.obj", std::vector<std::filesystem::path>{}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent/base.obj: cannot open")));
}

}  // namespace
}  // namespace sparsemorph
