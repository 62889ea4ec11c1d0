#pragma once
// Internal to the generator: sampling the head's distance field (head_surface.cpp).
#include <glm/vec3.hpp>

namespace sparsemorph::assets::head {

// The outermost point of the rest surface on the ray from `origin` (inside the head) along the
// unit vector `direction`.
glm::dvec3 sampleSurface(const glm::dvec3& origin, const glm::dvec3& direction);

// Signed distance to the lips alone (the texture paints them).
double lipDistance(const glm::dvec3& p);

}  // namespace sparsemorph::assets::head
