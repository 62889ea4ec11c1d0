#pragma once
// Bounds of posed meshes and the camera that frames them.
#include <limits>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::infinity()};
  glm::vec3 max{-std::numeric_limits<float>::infinity()};
  bool empty() const { return !(min.x <= max.x); }
  void add(const glm::vec3& p);
  void add(const Bounds& b);
  Bounds transformed(const glm::mat4& m) const;  // bounds of the 8 transformed corners
};

// Bounds that contain the mesh posed with these weights, without evaluating it: the base bounds
// widened per component by each active target's delta range times its weight. O(targets) once
// the per-target ranges are known; exact for a single target at weight 0 or 1.
Bounds conservativeBounds(const MorphMesh& mesh, std::span<const float> weights);

struct Camera {
  float yawDegrees = 20.0f;   // around +y; 0 looks at the +z side
  float pitchDegrees = 8.0f;  // above the horizon
  float distance = 0.0f;      // 0: frame the bounds
  float fovDegrees = 30.0f;   // vertical field of view
};

struct CameraMatrices {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};  // Vulkan clip space: depth 0..1, y down
};

// The rule every caller's camera meets (the tools' --camera, Python's camera=, C++): yaw and pitch
// finite, distance 0 (frame the bounds) or more and finite, the field of view in (0, 180)
// degrees. RequestError naming the values otherwise.
void checkCamera(const Camera& camera);

// The camera looking at `framing` (world space) with this aspect (width / height); checkCamera's
// rule holds or it throws.
CameraMatrices frameCamera(const Camera& camera, const Bounds& framing, float aspect);

}  // namespace sparsemorph
