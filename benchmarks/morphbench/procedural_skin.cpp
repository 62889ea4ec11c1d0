#include "procedural_skin.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

namespace morphbench {
namespace {

std::pair<float, float> heightRange(const sparsemorph::MorphMesh& mesh) {
  float lo = INFINITY, hi = -INFINITY;
  for (const glm::vec3& p : mesh.positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  return {lo, std::max(hi, lo + 1e-6f)};
}

}  // namespace

sparsemorph::SkinWeights makeSpineSkin(const sparsemorph::MorphMesh& mesh, std::uint32_t joints) {
  sparsemorph::SkinWeights skin;
  skin.influences = 4;
  const auto [lo, hi] = heightRange(mesh);
  const float step = (hi - lo) / static_cast<float>(std::max(joints, 2u) - 1);
  for (const glm::vec3& p : mesh.positions) {
    const float at = std::clamp((p.y - lo) / step, 0.0f, static_cast<float>(joints - 1));
    const auto below = static_cast<std::uint16_t>(std::min<float>(std::floor(at), static_cast<float>(joints - 1)));
    const auto above = static_cast<std::uint16_t>(std::min<std::uint32_t>(below + 1u, joints - 1));
    const float f = at - below;
    skin.joints.insert(skin.joints.end(), {below, above, 0, 0});
    skin.weights.insert(skin.weights.end(), {1.0f - f, below == above ? 0.0f : f, 0.0f, 0.0f});
    skin.maxJoint = std::max(skin.maxJoint, above);
  }
  return skin;
}

std::vector<glm::mat4> spineJoints(const sparsemorph::MorphMesh& mesh, std::uint32_t joints, float t) {
  const auto [lo, hi] = heightRange(mesh);
  const float step = (hi - lo) / static_cast<float>(std::max(joints, 2u) - 1);
  std::vector<glm::mat4> out;
  glm::mat4 world = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, lo, 0.0f));
  for (std::uint32_t j = 0; j < joints; ++j) {
    if (j > 0) world = glm::translate(world, glm::vec3(0.0f, step, 0.0f));
    const float angle = 0.25f * std::sin(std::numbers::pi_v<float> * t + 0.5f * static_cast<float>(j)) / static_cast<float>(joints);
    world = glm::rotate(world, angle, glm::vec3(0.0f, 0.0f, 1.0f));
    const glm::mat4 inverseBind = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -(lo + step * static_cast<float>(j)), 0.0f));
    out.push_back(world * inverseBind);
  }
  return out;
}

}  // namespace morphbench
