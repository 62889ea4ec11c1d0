// Loaded assets on the GPU: every sample primitive posed and checked against the reference, the
// baked OBJ of a pose used as a target of the same rig, and morphrender's exit codes and output.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "run_command.h"
#include "sample_files.h"
#include "temp_dir.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const char* kSampleFiles[] = {
    "SimpleMorph/glTF/SimpleMorph.gltf",
    "SparseMorphCube_tinygltf280/singleBlendshapeCube_sparse.glb",
    "MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf",
    "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
    "AnimatedMorphSphere/glTF/AnimatedMorphSphere.gltf",
    "BlenderIO_01_cs_morph/01_cs_morph.gltf",
    "BlenderIO_01_morphed_cube/01_morphed_cube.gltf",
};

TEST_F(GpuTest, EverySamplePrimitiveMatchesTheReference) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  REQUIRE_SAMPLES();
  for (const char* file : kSampleFiles) {
    SCOPED_TRACE(file);
    const MorphAsset asset = loadGltf(kSamples / file);
    std::vector<PoseRequest> poses(1);  // default weights
    for (const auto& a : asset.animations) {
      for (float s : {0.3f, 0.7f}) {
        PoseRequest r;
        r.animation = a.name;
        r.time = a.start + s * (a.end - a.start);
        poses.push_back(r);
      }
    }
    for (const PoseRequest& request : poses) {
      const auto weights = resolveMeshWeights(asset, request);
      for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
        for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
          std::unique_ptr<MorphEvaluator> made;  // a skinned mesh past a profile's 4 storage buffers: refused by name
          SKIP_IF_THE_PROFILE_REFUSES(made = std::make_unique<MorphEvaluator>(context().device(), prim.geometry));
          MorphInstance instance = made->createInstance();
          instance.setWeights(weights[m]);
          evaluate(instance);
          expectMatchesReference(prim.geometry, instance, weights[m]);
        }
      }
    }
  }
}

const char* kGrid =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0\nvt 0.5 1\n"
    "f 1/1 2/2 3/3 4/4\nf 2/5 5/2 6/3 3/6\n";

TEST_F(GpuTest, BakedObjPoseIsAValidTargetOfTheSameRig) {
  TempDir dir;
  const auto base = dir.write("rig/base.obj", kGrid);
  dir.write("rig/lift.obj", "v 0 0 0\nv 1 0 0.25\nv 1 1 0.5\nv 0 1 0\nv 2 0 0\nv 2 1 0\n");
  dir.write("rig/slide.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2.5 0 0\nv 2 1 0\n");
  const MorphAsset rig = loadObjTargetSet(base, dir.path() / "rig");
  PoseRequest request;
  request.namedWeights = {{"lift", 1.0f}, {"slide", 0.0f}};
  const auto weights = resolveMeshWeights(rig, request);
  const auto pose = evaluateAssetPose(context().device(), rig, weights);
  std::ostringstream obj;
  writePoseObj(rig, pose, obj);
  EXPECT_THAT(obj.str(), HasSubstr("o mesh0_prim0\n"));
  const auto baked = dir.write("baked/lift_again.obj", obj.str());

  // Loaded back as a target of the same base, the baked pose reproduces the "lift" target.
  const MorphAsset again = loadObjTargetSet(base, std::vector<std::filesystem::path>{baked});
  const MorphMesh& original = rig.meshes[0].primitives[0].geometry;
  const MorphMesh& reloaded = again.meshes[0].primitives[0].geometry;
  ASSERT_EQ(reloaded.vertexCount(), original.vertexCount());
  std::vector<glm::vec3> want(original.vertexCount(), glm::vec3(0.0f));
  std::vector<glm::vec3> got(original.vertexCount(), glm::vec3(0.0f));
  for (const auto& d : original.targets[0].deltas) want[d.vertex] = d.position;
  for (const auto& d : reloaded.targets[0].deltas) got[d.vertex] = d.position;
  const double tolerance = precisionBound(original, weights[0]).position + 1e-6;
  for (std::size_t v = 0; v < want.size(); ++v) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[v][c], want[v][c], tolerance) << "vertex " << v;
  }
}

const std::string kMorphrender = SPARSEMORPH_MORPHRENDER;
const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;

TEST(Morphrender, ExportsOneGroupPerPrimitiveInFileOrder) {
  REQUIRE_SAMPLES();
  TempDir dir;
  const auto out = dir.path() / "pose.obj";
  const auto r = runCommand("'" + kMorphrender + "' '" + (kSamples / "MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf").string() +
                            "' --weight-index 0=1 --validation --export-obj '" + out.string() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(out);
  std::string line;
  std::vector<std::string> groups;
  std::vector<int> vertices;
  while (std::getline(in, line)) {
    if (line.rfind("o ", 0) == 0) {
      groups.push_back(line.substr(2));
      vertices.push_back(0);
    } else if (line.rfind("v ", 0) == 0) {
      ++vertices.back();
    }
  }
  EXPECT_EQ(groups, (std::vector<std::string>{"mesh0_prim0", "mesh0_prim1"}));
  EXPECT_EQ(vertices, (std::vector<int>{21, 9}));
}

TEST(Morphrender, InfoListsTargetsAndMemory) {
  REQUIRE_SAMPLES();
  const auto r = runCommand("'" + kMorphrender + "' '" + (kSamples / "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf").string() + "' --info");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("24 vertices"));
  EXPECT_THAT(r.output, HasSubstr("target 1 'target_1'"));
  EXPECT_THAT(r.output, HasSubstr("LINEAR"));
  EXPECT_THAT(r.output, HasSubstr("memory: sparse deltas"));
}

// --info says how the sparse methods store each primitive's targets on CPU devices and GPUs:
// dense rows and sparse records, every target with deltas one or the other, and no more rows
// on GPUs, whose share is higher; and the size of sparse's packed records there.
TEST(Morphrender, InfoSaysHowEachTargetIsStored) {
  const auto r = runCommand("'" + kMorphrender + "' '" +
                            (std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets/head/head.glb").string() + "' --info");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::regex line(
      "encodings \\(dense rows / sparse records\\): CPU devices \\(above ([0-9]+)% of the vertices\\): sparse-vertex "
      "([0-9]+) / ([0-9]+), sparse ([0-9]+) / ([0-9]+); GPUs \\(above ([0-9]+)% of the vertices\\): sparse-vertex "
      "([0-9]+) / ([0-9]+), sparse ([0-9]+) / ([0-9]+); sparse's packed records \\(GPUs\\): ([0-9.]+) B a delta");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, line)) << r.output;
  const auto n = [&](int i) { return std::stoi(m[i].str()); };
  for (const int first : {2, 4, 7, 9}) EXPECT_EQ(n(first) + n(first + 1), 52) << "the head's 52 targets, each one way";
  EXPECT_LT(n(1), n(6)) << "a lower share on CPU devices";
  EXPECT_GE(n(2), n(7));
  EXPECT_GT(n(2), 0) << "some of the head's targets move more than the CPU share";
  const double packedBytes = std::stod(m[11].str());
  EXPECT_GT(packedBytes, 4.0);
  EXPECT_LT(packedBytes, 12.0) << "well under the 16 bytes of a plain record";
}

// An OBJ export carries float noise on the vertices a target does not move; --epsilon drops it
// at load and --info says how much and what it costs.
TEST(Morphrender, EpsilonDropsNoiseDeltasAndInfoReportsTheError) {
  TempDir dir;
  const auto base = dir.write("base.obj", kGrid);
  dir.write("t/lift.obj", "v 0 0 0.000001\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nv 2 0 0.000002\nv 2 1 0\n");
  const std::string command = "'" + kMorphrender + "' '" + base.string() + "' --targets '" + (dir.path() / "t").string() + "' --info";
  const auto plain = runCommand(command);
  ASSERT_EQ(plain.exitCode, 0) << plain.output;
  const auto pruned = runCommand(command + " --epsilon 1e-5");
  ASSERT_EQ(pruned.exitCode, 0) << pruned.output;
  EXPECT_THAT(pruned.output, HasSubstr("epsilon 1e-05"));
  EXPECT_THAT(pruned.output, HasSubstr("worst error at weight 1: position 2e-06"));
  // The lift tilts the normals of every vertex that shares a face with it; only the far corner's
  // 2e-6 noise (its normal change 2.8e-6, below the epsilon's share of a unit vector) goes.
  EXPECT_THAT(plain.output, HasSubstr("target 0 'lift': 8 deltas"));
  EXPECT_THAT(pruned.output, HasSubstr("dropped 1 of 8 deltas"));
  EXPECT_THAT(pruned.output, HasSubstr("target 0 'lift': 7 deltas"));
  const auto bad = runCommand(command + " --epsilon -1");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_THAT(bad.output, HasSubstr("--epsilon takes a non-negative distance"));
}

// --method auto picks from the device's cost model, says what and why, and renders with it.
TEST(Morphrender, MethodAutoSaysWhatItPickedAndWhy) {
  TempDir dir;
  const std::string out = (dir.path() / "auto.png").string();
  const auto r = runCommand("SPARSEMORPH_CACHE_DIR='" + (dir.path() / "cache").string() + "' '" + kMorphrender + "' '" +
                            (std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets/head/head.glb").string() +
                            "' --weight jawOpen=1 --method auto --size 64x64 --validation --out '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--method auto: "));
  EXPECT_THAT(r.output, HasSubstr("predicted"));
  EXPECT_THAT(r.output, HasSubstr("calibrated now and cached"));
  EXPECT_TRUE(std::filesystem::exists(out));
  const auto bad = runCommand("'" + kMorphrender + "' x.glb --method fastest --out y.png");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_THAT(bad.output, HasSubstr("auto)"));
}

TEST(Morphrender, UnknownTargetNameListsTheValidOnesAndIsBadUsage) {
  TempDir dir;
  const auto base = dir.write("base.obj", kGrid);
  dir.write("t/blink.obj", "v 0 0 0\nv 1 0 0\nv 1 1 1\nv 0 1 0\nv 2 0 0\nv 2 1 0\n");
  const std::string command = "'" + kMorphrender + "' '" + base.string() + "' --targets '" + (dir.path() / "t").string() +
                              "' --export-obj '" + (dir.path() / "out.obj").string() + "' ";
  const auto r = runCommand(command + "--weight smile=1");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_THAT(r.output, HasSubstr("no target named 'smile' (targets: blink)"));
  const auto typo = runCommand(command + "--weight Blnk=1");
  EXPECT_EQ(typo.exitCode, 2);
  EXPECT_THAT(typo.output, HasSubstr("no target named 'Blnk'; did you mean 'blink'? (targets: blink)"));
  const auto index = runCommand(command + "--weight-index 3=1");
  EXPECT_EQ(index.exitCode, 2);
  EXPECT_THAT(index.output, HasSubstr("no mesh has a target with index 3 (indices run 0 to 0)"));
}

// The head's 52 targets: the nearest name, and the list cut short. Its one animation by index too.
TEST(Morphrender, ATypoGetsTheNearestTargetAndAnAnimationGoesByIndex) {
  TempDir dir;
  const std::string head = "'" + kMorphrender + "' '" + (kRoot / "assets/head/head.glb").string() + "' ";
  const std::string scratch = " --export-obj '" + (dir.path() / "scratch.obj").string() + "'";
  const auto r = runCommand(head + "--weight jawOpn=1" + scratch);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_THAT(r.output, HasSubstr("did you mean 'jawOpen'? (52 targets: eyeBlinkLeft,"));
  EXPECT_THAT(r.output, HasSubstr("and 44 more)"));
  EXPECT_LT(r.output.size(), 400u) << r.output;
  const std::string byName = (dir.path() / "name.obj").string(), byIndex = (dir.path() / "index.obj").string();
  EXPECT_EQ(runCommand(head + "--time 0.4 --animation loop --export-obj '" + byName + "'").exitCode, 0);
  EXPECT_EQ(runCommand(head + "--time 0.4 --animation 0 --export-obj '" + byIndex + "'").exitCode, 0);
  EXPECT_EQ(readText(byName), readText(byIndex));
  const auto past = runCommand(head + "--time 0.4 --animation 1" + scratch);
  EXPECT_EQ(past.exitCode, 2);
  EXPECT_THAT(past.output, HasSubstr("no animation with index 1 (indices run 0 to 0)"));
  const auto missing = runCommand("'" + kMorphrender + "' '" + (dir.path() / "absent.glb").string() + "' --info");
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_THAT(missing.output, HasSubstr("absent.glb: cannot open the file (no such file)"));
  const auto nothing = runCommand(head + "--weight jawOpen=1");
  EXPECT_EQ(nothing.exitCode, 2);
  EXPECT_THAT(nothing.output, HasSubstr("nothing to do: name an output"));
  EXPECT_THAT(nothing.output, Not(HasSubstr("usage:")));
  const auto samples = runCommand(head + "--samples 3" + scratch);
  EXPECT_EQ(samples.exitCode, 2);
  EXPECT_THAT(samples.output, HasSubstr("--samples: MSAA samples must be 1, 2, 4 or 8, not 3"));  // the library's rule
  const auto shading = runCommand(head + "--shading flat" + scratch);
  EXPECT_EQ(shading.exitCode, 2);
  EXPECT_THAT(shading.output, HasSubstr("--shading: shading takes lit, normals or heat, not 'flat'"));
  const auto camera = runCommand(head + "--camera 0,0,0,200" + scratch);
  EXPECT_EQ(camera.exitCode, 2);
  EXPECT_THAT(camera.output, HasSubstr("--camera: camera: yaw and pitch finite"));
}

TEST(Morphrender, BadFileFailsWithItsName) {
  TempDir dir;
  const auto bad = dir.write("broken.gltf", "{ nope");
  const auto r = runCommand("'" + kMorphrender + "' '" + bad.string() + "' --info");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_THAT(r.output, HasSubstr(bad.string() + ": not a valid glTF file"));
}

TEST(Morphrender, BadArgumentsExitWithTwo) {
  EXPECT_EQ(runCommand("'" + kMorphrender + "' --frobnicate").exitCode, 2);
  EXPECT_EQ(runCommand("'" + kMorphrender + "' a.gltf --weight nonumber --info").exitCode, 2);
}

// --export-obj of a skinned character writes its skinned positions in world space (glTF ignores a
// skinned mesh's own node transform); the pose is the file's animation at --time.
TEST(Morphrender, ExportObjOfASkinnedCharacterIsSkinnedInWorldSpace) {
  REQUIRE_SAMPLES();
  TempDir dir;
  const std::filesystem::path file = kSamples / "CesiumMan/glTF-Binary/CesiumMan.glb";
  const std::string out = (dir.path() / "man.obj").string();
  const auto r = runCommand("'" + kMorphrender + "' '" + file.string() + "' --time 1.25 --export-obj '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const MorphAsset asset = loadGltf(file);
  const AssetPrimitive& p = asset.meshes[0].primitives[0];
  std::vector<MorphVertex> expected(p.geometry.vertexCount());
  for (std::size_t v = 0; v < expected.size(); ++v) {
    for (int c = 0; c < 3; ++c) expected[v].position[c] = p.geometry.positions[v][c], expected[v].normal[c] = p.geometry.normals[v][c];
  }
  skinVertices(expected, p.skin, skinMatrices(asset, 0, poseNodes(asset, 0, 1.25f)));
  std::ifstream in(out);
  std::string line;
  std::size_t v = 0;
  float worst = 0.0f, moved = 0.0f;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    ASSERT_LT(v, expected.size());
    std::istringstream s(line.substr(2));
    glm::vec3 q;
    s >> q.x >> q.y >> q.z;
    const glm::vec3 e(expected[v].position[0], expected[v].position[1], expected[v].position[2]);
    worst = std::max(worst, glm::distance(q, e));
    moved = std::max(moved, glm::distance(q, p.geometry.positions[v]));
    ++v;
  }
  EXPECT_EQ(v, expected.size());
  EXPECT_LT(worst, 1e-5f);
  EXPECT_GT(moved, 0.1f) << "the bind pose in mesh space is not the skinned pose";
}

}  // namespace
}  // namespace sparsemorph::test
