// The rest surface of the head as a signed distance field, and sampling it along rays.
//
// The field is built from ellipsoids, capsules and spheres joined by the polynomial smooth
// minimum (Inigo Quilez, "smooth minimum", iquilezles.org/articles/smin), which blends two
// shapes only where their distances are within k of each other, so every feature stays local.
// The ellipsoid distance is Quilez's first-order approximation (iquilezles.org/articles/
// ellipsoids): not exact, which is why the ray marcher below steps at 0.7 of it.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "head_features.h"
#include "head_model.h"
#include "head_surface.h"

namespace sparsemorph::assets::head {
namespace {

double ellipsoid(const dvec3& p, const dvec3& centre, const dvec3& radii) {
  const dvec3 q = p - centre;
  const double k0 = glm::length(q / radii);
  const double k1 = glm::length(q / (radii * radii));
  return k1 > 0.0 ? k0 * (k0 - 1.0) / k1 : -std::min({radii.x, radii.y, radii.z});
}

// A capsule whose radius goes linearly from ra at a to rb at b.
double taperedCapsule(const dvec3& p, const dvec3& a, const dvec3& b, double ra, double rb) {
  const dvec3 ab = b - a;
  const double h = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - a - ab * h) - (ra + (rb - ra) * h);
}

double capsule(const dvec3& p, const dvec3& a, const dvec3& b, double r) { return taperedCapsule(p, a, b, r, r); }

double smin(double a, double b, double k) {
  const double h = std::max(k - std::fabs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double smax(double a, double b, double k) { return -smin(-a, -b, k); }

// Skull, face, jaw and neck: the large masses.
double masses(const dvec3& q) {
  double d = ellipsoid(q, {0.0, 0.03, -0.012}, {0.077, 0.093, 0.098});                        // cranium
  d = smin(d, ellipsoid(q, {0.0, -0.032, 0.028}, {0.061, 0.066, 0.066}), 0.03);                // maxilla
  d = smin(d, capsule(q, {0.058, -0.04, -0.01}, {0.023, -0.1, 0.062}, 0.013), 0.025);      // jaw line
  d = smin(d, ellipsoid(q, {0.0, -0.1, 0.068}, {0.024, 0.017, 0.019}), 0.016);                  // chin
  d = smin(d, ellipsoid(q, {0.047, -0.006, 0.052}, {0.02, 0.015, 0.026}), 0.02);               // cheekbone
  d = smin(d, taperedCapsule(q, {0.047, 0.027, 0.068}, {0.0, 0.024, 0.086}, 0.006, 0.0095), 0.012);  // brow ridge
  const double neck = smax(capsule(q, {0.0, -0.06, -0.02}, {0.0, -0.3, -0.02}, 0.058), -(q.y + 0.175), 0.012);
  return smin(d, neck, 0.03);
}

double ears(const dvec3& q) {
  const double ear = ellipsoid(q, {0.073, -0.006, -0.014}, {0.011, 0.031, 0.019});
  const double concha = ellipsoid(q, {0.083, -0.01, -0.01}, {0.0075, 0.017, 0.011});
  return smax(ear, -concha, 0.004);
}

}  // namespace

double headDistance(const dvec3& p) {
  using namespace feature;
  const dvec3 q{std::fabs(p.x), p.y, p.z};  // left-right symmetric
  double d = masses(q);
  d = smax(d, -ellipsoid(q, {0.0315, 0.001, 0.092}, {0.019, 0.014, 0.02}), 0.01);  // eye socket
  d = smin(d, glm::length(q - kEyeCentre) - (kEyeRadius + kLidThickness), 0.003);   // lids over the eyeball
  d = smin(d, taperedCapsule(q, {0.0, 0.012, 0.088}, {0.0, -0.04, 0.1125}, 0.0062, 0.0094), 0.01);  // nose
  d = smin(d, ellipsoid(q, {0.0115, -0.0425, 0.0985}, {0.0075, 0.0055, 0.0065}), 0.012);  // nostril wing
  d = smin(d, ellipsoid(q, {0.0, -0.07, 0.07}, {0.03, 0.03, 0.027}), 0.012);  // the muzzle the lips sit on
  d = smin(d, capsule(q, kUpperLipCorner, kUpperLipMiddle, kUpperLipRadius), 0.004);
  d = smin(d, capsule(q, kLowerLipCorner, kLowerLipMiddle, kLowerLipRadius), 0.003);  // keeps the lips' crease
  return smin(d, ears(q), 0.006);
}

double lipDistance(const dvec3& p) {
  using namespace feature;
  const dvec3 q{std::fabs(p.x), p.y, p.z};
  return std::min(capsule(q, kUpperLipCorner, kUpperLipMiddle, kUpperLipRadius),
                  capsule(q, kLowerLipCorner, kLowerLipMiddle, kLowerLipRadius));
}

dvec3 sampleSurface(const dvec3& origin, const dvec3& direction) {
  // March in from outside the head toward the origin (which is inside): the first crossing is
  // the outermost surface along the ray. Steps never exceed 0.7 of the distance, so no surface
  // is stepped over; then bisection pins the crossing down.
  double outside = 0.4;
  double t = outside;
  for (int i = 0; i < 2000; ++i) {
    const double d = headDistance(origin + direction * t);
    if (d <= 0.0) break;
    outside = t;
    t -= std::max(0.7 * d, 1e-5);
    if (t <= 0.0) {
      t = 0.0;
      break;
    }
  }
  double inside = t;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (inside + outside);
    (headDistance(origin + direction * mid) > 0.0 ? outside : inside) = mid;
  }
  return origin + direction * (0.5 * (inside + outside));
}

double smoothstep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double bump(const dvec3& p, const dvec3& centre, const dvec3& radii) {
  const dvec3 q = (p - centre) / radii;
  const double s = glm::dot(q, q);
  return s >= 1.0 ? 0.0 : (1.0 - s) * (1.0 - s);
}

}  // namespace sparsemorph::assets::head
