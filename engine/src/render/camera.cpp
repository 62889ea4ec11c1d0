#include "sparsemorph/render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "sparsemorph/error.h"
#include "util/text_format.h"

namespace sparsemorph {

void Bounds::add(const glm::vec3& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}
void Bounds::add(const Bounds& b) {
  if (b.empty()) return;
  add(b.min);
  add(b.max);
}
Bounds Bounds::transformed(const glm::mat4& m) const {
  Bounds out;
  if (empty()) return out;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
    out.add(glm::vec3(m * glm::vec4(corner, 1.0f)));
  }
  return out;
}

Bounds conservativeBounds(const MorphMesh& mesh, std::span<const float> weights) {
  Bounds base;
  for (const glm::vec3& p : mesh.positions) base.add(p);
  glm::vec3 grow(0.0f);
  glm::vec3 shrink(0.0f);
  for (std::size_t t = 0; t < mesh.targets.size() && t < weights.size(); ++t) {
    const float w = weights[t];
    if (!std::isfinite(w) || w == 0.0f || mesh.targets[t].deltas.empty()) continue;
    glm::vec3 lo(0.0f), hi(0.0f);
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      lo = glm::min(lo, d.position);
      hi = glm::max(hi, d.position);
    }
    grow += glm::max(lo * w, hi * w);
    shrink += glm::min(lo * w, hi * w);
  }
  if (!base.empty()) {
    base.min += shrink;
    base.max += grow;
  }
  return base;
}

void checkCamera(const Camera& c) {
  if (std::isfinite(c.yawDegrees) && std::isfinite(c.pitchDegrees) && std::isfinite(c.distance) && c.distance >= 0.0f &&
      c.fovDegrees > 0.0f && c.fovDegrees < 180.0f) {
    return;
  }
  throw RequestError("camera: yaw and pitch finite, distance 0 (frame) or more, the field of view in (0, 180) degrees; not " +
                     util::formatNumbers("yaw %g, pitch %g, distance %g", c.yawDegrees, c.pitchDegrees, c.distance) +
                     util::formatNumbers(", fov %g", c.fovDegrees));
}

CameraMatrices frameCamera(const Camera& camera, const Bounds& framing, float aspect) {
  checkCamera(camera);
  const glm::vec3 center = framing.empty() ? glm::vec3(0.0f) : 0.5f * (framing.min + framing.max);
  const float radius = framing.empty() ? 1.0f : std::max(0.5f * glm::length(framing.max - framing.min), 1e-6f);
  const float fov = glm::radians(std::clamp(camera.fovDegrees, 1.0f, 170.0f));
  // The bounding sphere fits the narrower of the two fields of view.
  const float halfFov = std::min(fov * 0.5f, std::atan(std::tan(fov * 0.5f) * aspect));
  const float distance = camera.distance > 0.0f ? camera.distance : radius / std::sin(halfFov) * 1.02f;
  const float yaw = glm::radians(camera.yawDegrees);
  const float pitch = glm::radians(camera.pitchDegrees);
  const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  CameraMatrices m;
  m.view = glm::lookAtRH(center + dir * distance, center, glm::vec3(0.0f, 1.0f, 0.0f));
  const float nearPlane = std::max(distance - radius * 1.5f, distance * 1e-3f);
  const float farPlane = distance + radius * 1.5f;
  m.projection = glm::perspectiveRH_ZO(fov, aspect, nearPlane, farPlane);
  m.projection[1][1] *= -1.0f;  // Vulkan's y points down
  return m;
}

}  // namespace sparsemorph
