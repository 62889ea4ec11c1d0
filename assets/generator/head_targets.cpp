// Each target is the rest head moved one way: the jaw turned about its hinge, lids re-sampled
// over the eyeballs, eyeballs turned, the tongue pushed out, or skin moved by smooth bumps that
// are exactly zero outside their ellipsoid (so every target is sparse, as real ARKit rigs: a
// blink moves a few percent of the vertices, the jaw and the cheek puff a quarter).
#include "head_targets.h"

#include <cmath>
#include <functional>
#include <numbers>

#include <glm/geometric.hpp>

#include "head_features.h"

namespace sparsemorph::assets::head {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kJawOpenAngle = 18.0 * kDegree;

// Which side of the mouth line a vertex moves with: +1 the jaw's, -1 the skull's, 0 on the line
// beyond the corners.
int mouthSide(const HeadModel& m, const VertexRole& r) {
  if (r.part == Part::Tongue) return 1;
  if (r.part == Part::Cavity) return r.beta > std::numbers::pi ? 1 : -1;
  if (r.part != Part::Skin || r.row < 0) return -1;  // eyeballs and the crown
  if (r.row != m.mouthRow) return r.row > m.mouthRow ? 1 : -1;
  return m.inSlit(r.row, r.column) ? (r.lower ? 1 : -1) : 0;
}

// How much a vertex turns with the jaw: all of the lower lip and chin, none of the upper lip;
// beyond the mouth's corners the cheek shares the turn over a band that widens with distance,
// and the whole turn fades out toward the neck and the ear.
double jawWeight(const HeadModel& m, std::size_t v) {
  using namespace feature;
  const VertexRole& r = m.roles[v];
  if (r.part == Part::Eyeball) return 0.0;
  if (r.part == Part::Tongue) return 1.0;
  if (r.part == Part::Cavity) {
    return smoothstep(0.8 * std::numbers::pi, 1.2 * std::numbers::pi, r.beta) *
           jawWeight(m, m.skin(m.mouthRow, r.column, true));
  }
  const dvec3 p = m.rest[v];
  const dvec3 corner = m.rest[m.skin(m.mouthRow, m.mouthLeftCorner)];
  const double x = std::fabs(p.x);
  const int side = mouthSide(m, r);
  double turn = 0.0;
  if (x < corner.x && p.z > corner.z - 0.012 && side != 0) {
    turn = side > 0 ? 1.0 : 0.0;
  } else {
    const double band = 0.003 + 0.6 * std::max(0.0, x - corner.x) + 0.6 * std::max(0.0, corner.z - p.z);
    turn = smoothstep(-band, band, corner.y - p.y);
  }
  const double reach = glm::length((p - dvec3(0.0, -0.075, 0.04)) / dvec3(0.075, 0.055, 0.075));
  return turn * (1.0 - smoothstep(0.85, 1.15, reach)) * smoothstep(-0.145, -0.118, p.y);  // not the neck
}

dvec3 rotateX(const dvec3& p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {p.x, p.y * c - p.z * s, p.y * s + p.z * c};
}

dvec3 rotateY(const dvec3& p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {p.x * c + p.z * s, p.y, -p.x * s + p.z * c};
}

// A smooth local push of the skin (and the cavity, unless skinOnly): `offset`, plus
// `alongNormal` metres along the rest normal, plus `pinch` times the way to the centre.
struct Field {
  dvec3 centre{0.0};
  dvec3 radii{0.01};
  dvec3 offset{0.0};
  int side = 0;  // 0 any, or only vertices on this side of the mouth line
  double alongNormal = 0.0;
  double pinch = 0.0;
  bool skinOnly = false;
};

Field mirrored(Field f) {
  f.centre.x = -f.centre.x;
  f.offset.x = -f.offset.x;
  return f;
}

void apply(const HeadModel& m, const Field& f, std::vector<dvec3>& out) {
  for (std::size_t v = 0; v < out.size(); ++v) {
    const VertexRole& r = m.roles[v];
    if (r.part == Part::Eyeball || r.part == Part::Tongue || (f.skinOnly && r.part != Part::Skin)) continue;
    if (f.side != 0 && mouthSide(m, r) != f.side) continue;
    const double w = bump(m.rest[v], f.centre, f.radii);
    if (w == 0.0) continue;
    const dvec3 inward{f.centre.x - m.rest[v].x, 0.0, 0.0};
    out[v] += w * (f.offset + f.alongNormal * m.restNormals[v] + f.pinch * inward);
  }
}

// Cavity vertices on the lips take their skin twin's position, bit for bit: no crack opens.
std::vector<dvec3> finished(const HeadModel& m, std::vector<dvec3> out) {
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (m.roles[v].original >= 0) out[v] = out[static_cast<std::size_t>(m.roles[v].original)];
  }
  return out;
}

std::vector<dvec3> fields(const HeadModel& m, std::initializer_list<Field> list) {
  std::vector<dvec3> out = m.rest;
  for (const Field& f : list) apply(m, f, out);
  return out;
}

std::vector<dvec3> jaw(const HeadModel& m, double angle, const dvec3& shift) {
  std::vector<dvec3> out = m.rest;
  for (std::size_t v = 0; v < out.size(); ++v) {
    const double w = jawWeight(m, v);
    if (w == 0.0) continue;
    out[v] = feature::kJawHinge + rotateX(m.rest[v] - feature::kJawHinge, angle * w) + shift * w;
  }
  return out;
}

// An eye's lids posed and its eyeball turned (pitch up, yaw toward +x), plus any skin fields.
std::vector<dvec3> eye(const HeadModel& m, int which, const LidPose& lids, double pitch, double yaw,
                       std::initializer_list<Field> extra = {}) {
  std::vector<dvec3> out = posedLids(m, which, lids);
  const dvec3 centre = m.eyes[static_cast<std::size_t>(which)].centre;
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (m.roles[v].part != Part::Eyeball || m.roles[v].eye != which) continue;
    out[v] = centre + rotateY(rotateX(m.rest[v] - centre, -pitch), yaw);
  }
  for (const Field& f : extra) apply(m, which == 0 ? f : mirrored(f), out);
  return out;
}

std::vector<dvec3> tongueOut(const HeadModel& m) {
  std::vector<dvec3> out = m.rest;
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (m.roles[v].part != Part::Tongue) continue;
    const double front = smoothstep(-m.tongueRadii.z, m.tongueRadii.z, m.rest[v].z - m.tongueCentre.z);
    out[v] += (0.3 + 0.7 * front) * dvec3(0.0, -0.004, 0.032);
  }
  return out;
}

using Shape = std::function<std::vector<dvec3>(const HeadModel&)>;

// The lips between the corners: centre, reach and a nudge, for the many mouth shapes.
Field lips(const HeadModel& m, const dvec3& nudge, const dvec3& offset, int side, dvec3 radii = {0.0, 0.0, 0.0}) {
  const dvec3 corner = m.rest[m.skin(m.mouthRow, m.mouthLeftCorner)];
  if (radii == dvec3(0.0)) radii = {corner.x * 1.5, 0.016, 0.03};
  return {.centre = dvec3(0.0, corner.y, feature::kMouthMiddle.z) + nudge, .radii = radii, .offset = offset, .side = side};
}

Field atCorner(const HeadModel& m, const dvec3& nudge, const dvec3& radii, const dvec3& offset, int side = 0) {
  return {.centre = m.rest[m.skin(m.mouthRow, m.mouthLeftCorner)] + nudge, .radii = radii, .offset = offset, .side = side};
}

std::vector<std::pair<const char*, Shape>> eyeShapes(int which) {
  const double in = which == 0 ? -1.0 : 1.0;  // toward the nose
  const Field squintCheek{.centre = {0.034, -0.02, 0.074}, .radii = {0.02, 0.012, 0.02}, .offset = {0.0, 0.0025, 0.001}};
  // Above the lid band only: the lid edges must still meet exactly.
  const Field browFollow{.centre = {0.032, 0.026, 0.082}, .radii = {0.03, 0.016, 0.026}, .offset = {0.0, -0.0009, 0.0}};
  return {
      {"eyeBlink", [=](const HeadModel& m) { return eye(m, which, {1.0, 1.0, 1.0}, 0, 0, {browFollow}); }},
      {"eyeLookDown", [=](const HeadModel& m) { return eye(m, which, {0.55, 1.15, 0}, -20 * kDegree, 0); }},
      {"eyeLookIn", [=](const HeadModel& m) { return eye(m, which, {}, 0, in * 25 * kDegree); }},
      {"eyeLookOut", [=](const HeadModel& m) { return eye(m, which, {}, 0, -in * 25 * kDegree); }},
      {"eyeLookUp", [=](const HeadModel& m) { return eye(m, which, {1.15, 1.05, 0}, 20 * kDegree, 0); }},
      {"eyeSquint", [=](const HeadModel& m) { return eye(m, which, {0.88, 0.45, 0}, 0, 0, {squintCheek}); }},
      {"eyeWide", [=](const HeadModel& m) { return eye(m, which, {1.45, 1.08, 0}, 0, 0); }},
  };
}

// One side's shape, for the left (+x) and mirrored for the right.
void sided(std::vector<HeadTarget>& out, const HeadModel& m, const char* name, const std::function<std::vector<Field>()>& left) {
  for (const bool isLeft : {true, false}) {
    std::vector<dvec3> p = m.rest;
    for (const Field& f : left()) apply(m, isLeft ? f : mirrored(f), p);
    out.push_back({std::string(name) + (isLeft ? "Left" : "Right"), finished(m, std::move(p))});
  }
}

void mouthShapes(std::vector<HeadTarget>& out, const HeadModel& m) {
  auto add = [&](const char* name, std::vector<dvec3> p) { out.push_back({name, finished(m, std::move(p))}); };
  add("jawForward", jaw(m, 0.0, {0.0, 0.0, 0.007}));
  add("jawLeft", jaw(m, 0.0, {0.008, 0.0, 0.0}));
  add("jawRight", jaw(m, 0.0, {-0.008, 0.0, 0.0}));
  add("jawOpen", jaw(m, kJawOpenAngle, dvec3(0.0)));
  add("mouthClose", fields(m, {lips(m, {0, -0.003, 0}, {0, 0.0045, 0.001}, 1), lips(m, {0, 0.003, 0}, {0, -0.0015, 0}, -1)}));
  add("mouthFunnel", fields(m, {lips(m, {}, {0, 0, 0.006}, 0), lips(m, {0, 0.004, 0}, {0, 0.004, 0}, -1, {0.02, 0.01, 0.03}),
                                lips(m, {0, -0.004, 0}, {0, -0.004, 0}, 1, {0.02, 0.01, 0.03})}));
  Field pucker = lips(m, {}, {0, 0, 0.009}, 0, {0.04, 0.025, 0.035});
  pucker.pinch = 0.3;
  add("mouthPucker", fields(m, {pucker}));
  add("mouthLeft", fields(m, {lips(m, {}, {0.007, 0, -0.001}, 0, {0.045, 0.03, 0.035})}));
  add("mouthRight", fields(m, {lips(m, {}, {-0.007, 0, -0.001}, 0, {0.045, 0.03, 0.035})}));
  sided(out, m, "mouthSmile", [&] {
    return std::vector<Field>{atCorner(m, {0.004, 0.002, -0.002}, {0.028, 0.024, 0.026}, {0.004, 0.0065, -0.003}),
                              {.centre = {0.04, -0.045, 0.062}, .radii = {0.02, 0.02, 0.02}, .offset = {0, 0.003, 0.002}}};
  });
  sided(out, m, "mouthFrown", [&] { return std::vector<Field>{atCorner(m, {}, {0.022, 0.024, 0.024}, {0.001, -0.006, 0})}; });
  sided(out, m, "mouthDimple", [&] { return std::vector<Field>{atCorner(m, {0.006, 0, -0.003}, dvec3(0.014), {0.0015, 0, -0.003})}; });
  sided(out, m, "mouthStretch", [&] { return std::vector<Field>{atCorner(m, {}, dvec3(0.026), {0.005, -0.003, -0.002})}; });
  add("mouthRollLower", fields(m, {lips(m, {0, -0.004, 0.003}, {0, 0.002, -0.005}, 1, {0.028, 0.008, 0.015})}));
  add("mouthRollUpper", fields(m, {lips(m, {0, 0.004, 0.003}, {0, -0.002, -0.005}, -1, {0.028, 0.008, 0.015})}));
  add("mouthShrugLower", fields(m, {lips(m, {0, -0.012, 0}, {0, 0.004, 0.002}, 1, dvec3(0.03))}));
  add("mouthShrugUpper", fields(m, {lips(m, {0, 0.006, 0}, {0, 0.003, 0.001}, -1, {0.028, 0.014, 0.03})}));
  sided(out, m, "mouthPress", [&] {
    return std::vector<Field>{lips(m, {0.012, 0, -0.005}, {0, -0.0015, 0}, -1, {0.018, 0.012, 0.02}),
                              lips(m, {0.012, 0, -0.005}, {0, 0.0015, 0}, 1, {0.018, 0.012, 0.02})};
  });
  sided(out, m, "mouthLowerDown", [&] { return std::vector<Field>{lips(m, {0.011, -0.005, -0.005}, {0, -0.005, -0.001}, 1, {0.02, 0.018, 0.025})}; });
  sided(out, m, "mouthUpperUp", [&] { return std::vector<Field>{lips(m, {0.011, 0.004, -0.003}, {0, 0.005, 0.0005}, -1, {0.02, 0.016, 0.025})}; });
}

void faceShapes(std::vector<HeadTarget>& out, const HeadModel& m) {
  auto add = [&](const char* name, std::vector<dvec3> p) { out.push_back({name, finished(m, std::move(p))}); };
  sided(out, m, "browDown", [] {
    return std::vector<Field>{{.centre = {0.03, 0.026, 0.084}, .radii = {0.028, 0.02, 0.03}, .offset = {-0.002, -0.005, 0.001}}};
  });
  add("browInnerUp", fields(m, {{.centre = {0.0, 0.03, 0.088}, .radii = {0.032, 0.022, 0.03}, .offset = {0, 0.006, 0}}}));
  sided(out, m, "browOuterUp", [] {
    return std::vector<Field>{{.centre = {0.042, 0.028, 0.074}, .radii = {0.022, 0.022, 0.028}, .offset = {0, 0.006, 0}}};
  });
  const Field puff{.centre = {0.047, -0.055, 0.046}, .radii = {0.05, 0.052, 0.066}, .alongNormal = 0.012, .skinOnly = true};
  add("cheekPuff", fields(m, {puff, mirrored(puff)}));
  sided(out, m, "cheekSquint", [] {
    return std::vector<Field>{{.centre = {0.036, -0.018, 0.072}, .radii = {0.02, 0.015, 0.02}, .offset = {0, 0.004, 0.001}}};
  });
  sided(out, m, "noseSneer", [] {
    return std::vector<Field>{{.centre = {0.012, -0.03, 0.1}, .radii = {0.014, 0.022, 0.02}, .offset = {0.001, 0.004, 0.0015}}};
  });
  add("tongueOut", tongueOut(m));
}

}  // namespace

std::vector<HeadTarget> arkitTargets(const HeadModel& m) {
  std::vector<HeadTarget> out;
  for (const int which : {0, 1}) {
    for (const auto& [name, shape] : eyeShapes(which)) {
      out.push_back({std::string(name) + (which == 0 ? "Left" : "Right"), finished(m, shape(m))});
    }
  }
  mouthShapes(out, m);
  faceShapes(out, m);
  return out;
}

}  // namespace sparsemorph::assets::head
