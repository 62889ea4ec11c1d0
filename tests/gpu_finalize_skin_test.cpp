// The finalize pass of a skinned mesh: the morph, then linear blend skinning of the position,
// normal and tangent by each instance's joint matrices, checked against the CPU reference morph
// skinned on the host (scene/skinning.h), which follows the glTF formulas.
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

// Two influences per vertex over three joints, the weights varying with the vertex, padded with
// a zero-weight third influence (as glTF's 4-wide sets are).
SkinWeights threeJointSkin(std::uint32_t vertices) {
  SkinWeights skin;
  skin.influences = 3;
  for (std::uint32_t v = 0; v < vertices; ++v) {
    const float a = 0.15f + 0.7f * float(v % 17) / 16.0f;
    skin.joints.insert(skin.joints.end(), {std::uint16_t(v % 3), std::uint16_t((v + 1) % 3), 0});
    skin.weights.insert(skin.weights.end(), {a, 1.0f - a, 0.0f});
  }
  skin.maxJoint = 2;
  return skin;
}

// Turns, a shear-free non-uniform scale and translations: normals then differ from positions'
// transform, so the inverse transpose is exercised.
std::vector<glm::mat4> jointMatrices(float phase) {
  std::vector<glm::mat4> j;
  j.push_back(glm::translate(glm::mat4(1.0f), {0.1f, -0.2f + phase, 0.05f}) *
              glm::rotate(glm::mat4(1.0f), 0.4f + phase, glm::vec3(0, 0, 1)));
  j.push_back(glm::rotate(glm::mat4(1.0f), -0.7f, glm::normalize(glm::vec3(1, 1, 0))) *
              glm::scale(glm::mat4(1.0f), {1.3f, 0.8f, 1.0f + phase}));
  j.push_back(glm::translate(glm::mat4(1.0f), {-0.3f, 0.0f, 0.2f}));
  return j;
}

struct Expected {
  std::vector<MorphVertex> vertices;
  std::vector<glm::vec4> tangents;
};

Expected skinnedReference(const MorphMesh& mesh, std::span<const float> w, const SkinWeights& skin,
                          std::span<const glm::mat4> joints) {
  const ReferencePose pose = evaluateReference(mesh, w);
  Expected e;
  e.vertices.resize(mesh.vertexCount());
  for (std::size_t v = 0; v < e.vertices.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      e.vertices[v].position[c] = float(pose.positions[v][c]);
      e.vertices[v].normal[c] = float(pose.normals[v][c]);
    }
  }
  for (const glm::dvec4& t : pose.tangents) e.tangents.emplace_back(t);
  skinVertices(e.vertices, skin, joints);
  if (!e.tangents.empty()) skinTangents(e.tangents, skin, joints);
  return e;
}

// Largest position, normal and tangent differences.
glm::dvec3 largestErrors(const Expected& e, const std::vector<MorphVertex>& got, const std::vector<glm::vec4>& tangents) {
  glm::dvec3 worst(0.0);
  for (std::size_t v = 0; v < got.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      worst.x = std::max(worst.x, double(std::fabs(got[v].position[c] - e.vertices[v].position[c])));
      worst.y = std::max(worst.y, double(std::fabs(got[v].normal[c] - e.vertices[v].normal[c])));
    }
  }
  for (std::size_t v = 0; v < tangents.size(); ++v) {
    worst.z = std::max(worst.z, double(glm::length(glm::vec3(tangents[v]) - glm::vec3(e.tangents[v]))));
    if (tangents[v].w != e.tangents[v].w) worst.z = std::numeric_limits<double>::infinity();
  }
  return worst;
}

TEST_F(GpuTest, TheFinalizePassSkinsPositionsNormalsAndTangentsAfterTheMorph) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 8, .density = 0.2, .seed = 31, .tangents = true});
  const SkinWeights skin = threeJointSkin(mesh.vertexCount());
  MorphEvaluator evaluator(context().device(), mesh, {.skin = &skin});
  EXPECT_EQ(evaluator.skinJointCount(), 3u);
  EXPECT_EQ(evaluator.memory().skinBytes, std::uint64_t(mesh.vertexCount()) * 3 * 8);
  MorphInstance instance = evaluator.createInstance();
  const auto w = makeRandomWeights(8, 5, 32, -1.0f, 1.5f);
  instance.setWeights(w);

  // No joints yet: the finalize pass leaves the morph as it is.
  EXPECT_FALSE(instance.skinned());
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);

  const auto joints = jointMatrices(0.0f);
  instance.setJointMatrices(joints);
  EXPECT_TRUE(instance.skinned());
  evaluate(instance);
  const Expected expected = skinnedReference(mesh, w, skin, joints);
  const glm::dvec3 err = largestErrors(expected, instance.readOutput(), instance.readOutputTangents());
  // Measured 3e-6 on lavapipe: the morph's stated precision (reference_evaluator.h) and fp32
  // rounding of a 3-term blend. Skinning moves the vertices by far more (checked next).
  EXPECT_LT(err.x, 5e-5);
  EXPECT_LT(err.y, 1e-4);
  EXPECT_LT(err.z, 1e-4);
  const Expected unskinned = skinnedReference(mesh, w, skin, std::vector<glm::mat4>(3, glm::mat4(1.0f)));
  EXPECT_GT(largestErrors(unskinned, instance.readOutput(), instance.readOutputTangents()).x, 0.1);

  // Asked not to skin (a method's read-back of the morph alone): the reference morph again.
  evaluate(instance, {.finalize = true, .skin = false});
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, EveryMemberOfABatchSkinsWithItsOwnJoints) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.3, .seed = 33});
  const SkinWeights skin = threeJointSkin(mesh.vertexCount());
  MorphEvaluator evaluator(context().device(), mesh, {.skin = &skin});
  const MorphEvaluator* members[3] = {&evaluator, &evaluator, &evaluator};
  MorphBatch batch(context().device(), members);
  const auto w = makeRandomWeights(6, 3, 34);
  std::vector<std::vector<glm::mat4>> joints;
  for (std::uint32_t m = 0; m < 3; ++m) {
    batch.setWeights(m, w);
    joints.push_back(jointMatrices(0.25f * float(m)));
    if (m < 2) batch.setJointMatrices(m, joints.back());  // member 2 stays unskinned
  }
  context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd); });
  for (std::uint32_t m = 0; m < 3; ++m) {
    SCOPED_TRACE(m);
    const auto used = m < 2 ? joints[m] : std::vector<glm::mat4>(3, glm::mat4(1.0f));
    const glm::dvec3 err = largestErrors(skinnedReference(mesh, w, skin, used), batch.readOutput(m), {});
    EXPECT_LT(err.x, 5e-5);
    EXPECT_LT(err.y, 1e-4);
  }
  EXPECT_FALSE(batch.skinned(2));
}

TEST_F(GpuTest, JointMatricesAndSkinsAreChecked) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 500, .targets = 2, .density = 0.3, .seed = 35});
  MorphEvaluator plain(context().device(), mesh);
  MorphInstance unskinned = plain.createInstance();
  EXPECT_THAT([&] { unskinned.setJointMatrices(jointMatrices(0.0f)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("without a skin")));

  const SkinWeights skin = threeJointSkin(mesh.vertexCount());
  MorphEvaluator evaluator(context().device(), mesh, {.skin = &skin});
  MorphInstance instance = evaluator.createInstance();
  EXPECT_THAT([&] { instance.setJointMatrices(std::vector<glm::mat4>(2)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("2 joint matrices; its skin names 3")));
  auto bad = jointMatrices(0.0f);
  bad[1][3][0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT([&] { instance.setJointMatrices(bad); }, ::testing::ThrowsMessage<Error>(HasSubstr("joint matrix 1 is not finite")));
  EXPECT_FALSE(instance.skinned());

  SkinWeights short_ = skin;
  short_.joints.resize(30);
  short_.weights.resize(30);
  EXPECT_THAT([&] { MorphEvaluator(context().device(), mesh, {.skin = &short_}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("30 joint influences (30 weights) for 500 vertices")));
}

}  // namespace
}  // namespace sparsemorph::test
