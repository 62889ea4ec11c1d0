#include "head_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <sparsemorph/assets/load_asset.h>

#include "head_features.h"
#include "head_surface.h"

namespace sparsemorph::assets::head {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kColumns = 192;
constexpr int kRows = 126;
// Sampling density: columns and rows bunch up on the face (a warp of the angle), where the
// features and most targets are, instead of spreading evenly over the back of the skull.
constexpr double kColumnWarp = 0.45;  // the face's columns are 1 / (1 - 0.45) = 1.8x denser
constexpr double kRowWarp = 0.4;
constexpr double kRowWarpCentre = 0.58;  // of the pole-to-pole range: the nose
constexpr double kSkinV = 0.875;  // the skin's share of the texture's height; the rest holds the small parts
constexpr double kDegree = kPi / 180.0;
constexpr double kUpperLidOpening = 3.4 * kDegree;  // lid edges above and below the slit row, at most
constexpr double kLowerLidOpening = 2.6 * kDegree;
constexpr double kLidBand = 2.4;  // lid band height in lid openings: the lid skin that slides
constexpr double kLidEdgeInset = 0.0003;  // lid edges sit just inside the eyeball: no gap shows
constexpr int kCavitySteps = 18;  // points on a cavity loop, both lips included

dvec3 rayDirection(double theta, double phi) {
  return {std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
}

double rowWarp(double v) { return v - kRowWarp * std::sin(2.0 * kPi * (v - kRowWarpCentre)) / (2.0 * kPi); }

template <class F>
int nearest(int from, int to, F&& distance) {
  int best = from;
  for (int i = from; i < to; ++i) if (distance(i) < distance(best)) best = i;
  return best;
}

// The opening of one lid at `column` of `eye`: an almond, zero at the corners. The upper lid
// peaks nearer the nose, the lower one nearer the temple, as real eyes do.
double lidOpening(const HeadModel& m, int eye, int column, bool upper) {
  const Eye& e = m.eyes[static_cast<std::size_t>(eye)];
  const double side = eye == 0 ? 1.0 : -1.0;
  const double inner = side * m.phi(e.innerColumn), outer = side * m.phi(e.outerColumn);
  const double t = (side * m.phi(column) - inner) / (outer - inner);
  if (t <= 0.0 || t >= 1.0) return 0.0;
  const double s = std::pow(t, upper ? 0.9 : 1.15);
  return (upper ? kUpperLidOpening : kLowerLidOpening) * std::pow(4.0 * s * (1.0 - s), 0.6);
}

int eyeOfColumn(const HeadModel& m, int column) {
  for (int eye = 0; eye < 2; ++eye) {
    const Eye& e = m.eyes[static_cast<std::size_t>(eye)];
    if (column >= std::min(e.innerColumn, e.outerColumn) && column <= std::max(e.innerColumn, e.outerColumn)) return eye;
  }
  return -1;
}

// The sampling angle of a skin vertex with one eye's lids posed: the lid band's rows are
// squeezed or stretched so that the slit row lands on the lid edge.
double lidTheta(const HeadModel& m, int eye, int row, int column, bool lower, const LidPose& pose) {
  const double theta = m.theta(row);
  const double up = lidOpening(m, eye, column, true);
  if (up <= 0.0 || eyeOfColumn(m, column) != eye) return theta;
  const double down = lidOpening(m, eye, column, false);
  const double meet = 0.85 * down;  // where the edges meet when shut, below the slit row
  const double centre = m.theta(m.eyeRow);
  const double bandUp = kLidBand * kUpperLidOpening, bandDown = kLidBand * kLowerLidOpening;
  const bool upperSide = row < m.eyeRow || (row == m.eyeRow && !lower);
  if (upperSide && theta > centre - bandUp) {
    const double edge = -pose.upper * up + (meet + pose.upper * up) * pose.close;
    return centre - bandUp + (theta - centre + bandUp) * (bandUp + edge) / bandUp;
  }
  if (!upperSide && theta < centre + bandDown) {
    const double edge = pose.lower * down + (meet - pose.lower * down) * pose.close;
    return centre + bandDown - (centre + bandDown - theta) * (bandDown - edge) / bandDown;
  }
  return theta;
}

dvec3 skinPoint(const HeadModel& m, int row, int column, bool lower, std::span<const LidPose, 2> lids) {
  double theta = m.theta(row);
  const int eye = eyeOfColumn(m, column);
  if (eye >= 0) theta = lidTheta(m, eye, row, column, lower, lids[static_cast<std::size_t>(eye)]);
  dvec3 p = sampleSurface(m.origin(), rayDirection(theta, m.phi(column)));
  if (eye >= 0 && row == m.eyeRow) {  // a lid edge or corner: onto the eyeball
    const Eye& e = m.eyes[static_cast<std::size_t>(eye)];
    p = e.centre + glm::normalize(p - e.centre) * (e.radius - kLidEdgeInset);
  }
  return p;
}

std::uint32_t addVertex(HeadModel& m, const VertexRole& role, const dvec3& p, glm::vec2 uv) {
  m.roles.push_back(role);
  m.rest.push_back(p);
  m.uvs.push_back(uv);
  return static_cast<std::uint32_t>(m.rest.size() - 1);
}

void addSkin(HeadModel& m) {
  const LidPose open[2] = {};
  auto v = [&](int r) { return static_cast<float>(kSkinV * (r + 1) / (kRows + 1)); };
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c <= kColumns; ++c) {
      const int unique = c % kColumns;
      const dvec3 p = c == kColumns ? m.rest[static_cast<std::size_t>(r * (kColumns + 1))] : skinPoint(m, r, unique, false, open);
      addVertex(m, {.row = r, .column = unique, .eye = eyeOfColumn(m, unique)}, p,
                {static_cast<float>(c) / kColumns, v(r)});
    }
  }
  addVertex(m, {}, sampleSurface(m.origin(), {0, 1, 0}), {0.5f, 0.0f});
  addVertex(m, {}, sampleSurface(m.origin(), {0, -1, 0}), {0.5f, static_cast<float>(kSkinV)});
  m.lowerCopies.assign(static_cast<std::size_t>(kRows * (kColumns + 1)), -1);
  for (const int r : {m.eyeRow, m.mouthRow}) {
    for (int c = 0; c < kColumns; ++c) {
      if (!m.inSlit(r, c)) continue;
      // The uv differs from the upper copy's by a hair, so that (position, uv) still names
      // one vertex where the closed lips coincide.
      m.lowerCopies[static_cast<std::size_t>(r * (kColumns + 1) + c)] = static_cast<std::int32_t>(
          addVertex(m, {.row = r, .column = c, .lower = true, .eye = eyeOfColumn(m, c)}, skinPoint(m, r, c, true, open),
                    {static_cast<float>(c) / kColumns, v(r) + 1e-4f}));
    }
  }
  for (int r = 0; r + 1 < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {  // counter-clockwise seen from outside
      const std::uint32_t a = m.skin(r, c, true), b = m.skin(r + 1, c), cc = m.skin(r, c + 1, true), d = m.skin(r + 1, c + 1);
      m.indices.insert(m.indices.end(), {a, b, cc, cc, b, d});
    }
  }
  const auto top = static_cast<std::uint32_t>(kRows * (kColumns + 1));
  for (int c = 0; c < kColumns; ++c) {
    m.indices.insert(m.indices.end(), {top, m.skin(0, c), m.skin(0, c + 1)});
    m.indices.insert(m.indices.end(), {top + 1, m.skin(kRows - 1, c + 1), m.skin(kRows - 1, c)});
  }
}

// Whether triangle (a, b, c), counter-clockwise, faces away from the point `inside`.
bool facesAway(const HeadModel& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, const dvec3& inside) {
  const dvec3 pa = m.rest[a], pb = m.rest[b], pc = m.rest[c];
  const dvec3 n = glm::cross(pb - pa, pc - pa);
  return glm::dot(n, inside - (pa + pb + pc) / 3.0) < 0.0;
}

// Appends the triangles, each with its winding reversed when `flip`.
void appendTriangles(HeadModel& m, std::vector<std::uint32_t>& tris, bool flip) {
  for (std::size_t i = 0; i < tris.size(); i += 3) {
    if (flip) std::swap(tris[i + 1], tris[i + 2]);
    m.indices.insert(m.indices.end(), tris.begin() + static_cast<std::ptrdiff_t>(i),
                     tris.begin() + static_cast<std::ptrdiff_t>(i + 3));
  }
}

std::uint32_t cavityCopy(HeadModel& m, std::uint32_t skinVertex, double beta, glm::vec2 uv) {
  VertexRole role = m.roles[skinVertex];
  role.part = Part::Cavity;
  role.beta = beta;
  role.original = static_cast<int>(skinVertex);
  return addVertex(m, role, m.rest[skinVertex], uv);
}

// The mouth cavity: a pocket behind the lips, one loop per column of the mouth slit from the
// upper lip's edge round the back to the lower lip's, closed at the corners by fans.
void addCavity(HeadModel& m) {
  const int right = kColumns - m.mouthLeftCorner, left = m.mouthLeftCorner;
  const double cornerX = m.rest[m.skin(m.mouthRow, left)].x;
  std::vector<std::vector<std::uint32_t>> loops;
  std::vector<dvec3> insides;
  for (int c = right + 1; c < left; ++c) {
    const dvec3 lip = m.rest[m.skin(m.mouthRow, c)];
    const double f = std::pow(std::max(0.0, 1.0 - std::pow(std::fabs(lip.x) / cornerX, 4.0)), 0.35);
    const double depth = 0.040 * (0.4 + 0.6 * f), up = 0.010 * (0.3 + 0.7 * f), down = 0.016 * (0.3 + 0.7 * f);
    const float u = static_cast<float>(0.13 + 0.115 * (c - right) / (left - right));
    std::vector<std::uint32_t> loop;
    for (int k = 0; k < kCavitySteps; ++k) {
      const double beta = 2.0 * kPi * k / (kCavitySteps - 1);
      const glm::vec2 uv{u, static_cast<float>(0.885 + 0.1 * k / (kCavitySteps - 1))};
      if (k == 0 || k == kCavitySteps - 1) {
        loop.push_back(cavityCopy(m, m.skin(m.mouthRow, c, k != 0), beta, uv));
        continue;
      }
      const double s = std::sin(beta / 2.0);
      const double lift = beta < kPi ? up * std::sin(beta) : -down * std::sqrt(-std::sin(beta));
      const dvec3 p{lip.x * (1.0 + 0.3 * s), lip.y + lift, lip.z - depth * std::pow(s, 0.6)};
      loop.push_back(addVertex(m, {.part = Part::Cavity, .row = m.mouthRow, .column = c, .beta = beta}, p, uv));
    }
    loops.push_back(std::move(loop));
    insides.push_back(lip + dvec3(0.0, -0.002, -0.5 * depth));
  }
  std::vector<std::uint32_t> tris;
  for (std::size_t j = 0; j + 1 < loops.size(); ++j) {
    for (int k = 0; k + 1 < kCavitySteps; ++k) {
      const auto& a = loops[j];
      const auto& b = loops[j + 1];
      tris.insert(tris.end(), {a[k], a[k + 1], b[k], b[k], a[k + 1], b[k + 1]});
    }
  }
  const std::uint32_t rightCorner = cavityCopy(m, m.skin(m.mouthRow, right), 0.0, {0.13f, 0.935f});
  const std::uint32_t leftCorner = cavityCopy(m, m.skin(m.mouthRow, left), 0.0, {0.245f, 0.935f});
  for (int k = 0; k + 1 < kCavitySteps; ++k) {
    tris.insert(tris.end(), {rightCorner, loops.front()[k + 1], loops.front()[k]});
    tris.insert(tris.end(), {leftCorner, loops.back()[k], loops.back()[k + 1]});
  }
  const std::size_t mid = loops.size() / 2;
  const int k = kCavitySteps / 2;
  appendTriangles(m, tris, facesAway(m, loops[mid][k], loops[mid][k + 1], loops[mid + 1][k], insides[mid]));
}

// A closed ellipsoid about `axes` (forward = z), planar-mapped along z into a square of the
// texture: the eyeballs (iris at the front pole) and the tongue.
void addEllipsoid(HeadModel& m, VertexRole role, const dvec3& centre, const dvec3& radii, int rings, int segments,
                  glm::vec2 uvCentre, float uvHalf, bool topView) {
  const auto first = static_cast<std::uint32_t>(m.rest.size());
  auto add = [&](const dvec3& unit) {
    const dvec3 p = centre + unit * radii;
    const glm::vec2 planar = topView ? glm::vec2(unit.x, -unit.z) : glm::vec2(unit.x, unit.y);
    return addVertex(m, role, p, {uvCentre.x + planar.x * uvHalf, uvCentre.y - planar.y * uvHalf});
  };
  add({0, 0, 1});
  for (int i = 1; i < rings; ++i) {
    const double a = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double b = 2.0 * kPi * j / segments;
      add({std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a)});
    }
  }
  const std::uint32_t back = add({0, 0, -1});
  auto ring = [&](int i, int j) { return first + 1 + static_cast<std::uint32_t>((i - 1) * segments + (j % segments)); };
  std::vector<std::uint32_t> tris;
  for (int j = 0; j < segments; ++j) {
    tris.insert(tris.end(), {first, ring(1, j), ring(1, j + 1)});
    tris.insert(tris.end(), {back, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      tris.insert(tris.end(), {ring(i, j), ring(i + 1, j), ring(i, j + 1), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)});
    }
  }
  appendTriangles(m, tris, !facesAway(m, tris[0], tris[1], tris[2], centre));  // outward: away from the centre
}

void layOut(HeadModel& m) {
  using namespace feature;
  m.columns = kColumns;
  m.rows = kRows;
  auto phiOf = [](const dvec3& p) { return std::atan2(p.x, p.z); };
  auto thetaOf = [&](const dvec3& p) { return std::acos(glm::normalize(p - m.origin()).y); };
  auto column = [&](const dvec3& p) { return nearest(kColumns / 2, kColumns, [&](int c) { return std::fabs(m.phi(c) - phiOf(p)); }); };
  auto row = [&](const dvec3& p) { return nearest(0, kRows, [&](int r) { return std::fabs(m.theta(r) - thetaOf(p)); }); };
  m.eyeRow = row(kEyeCentre + dvec3(0.0, 0.0, kEyeRadius));
  m.mouthRow = row(kMouthMiddle);
  m.mouthLeftCorner = column(kMouthCorner);
  const Eye left{kEyeCentre, kEyeRadius, column(kEyeInnerCorner), column(kEyeOuterCorner)};
  m.eyes = {left, Eye{{-kEyeCentre.x, kEyeCentre.y, kEyeCentre.z}, kEyeRadius, kColumns - left.innerColumn,
                      kColumns - left.outerColumn}};
  m.tongueCentre = {0.0, -0.084, 0.07};
  m.tongueRadii = {0.016, 0.0048, 0.021};
}

}  // namespace

double HeadModel::phi(int column) const {
  const double s = 2.0 * kPi * column / columns - kPi;  // the seam at the back, the face at columns / 2
  return s - kColumnWarp * std::sin(s);
}

double HeadModel::theta(int row) const { return kPi * (rowWarp((row + 1.0) / (rows + 1)) - rowWarp(0.0)); }

dvec3 HeadModel::origin() const { return feature::kRayOrigin; }

bool HeadModel::inSlit(int row, int column) const {
  if (row == mouthRow && column > columns - mouthLeftCorner && column < mouthLeftCorner) return true;
  if (row != eyeRow) return false;
  for (const Eye& e : eyes) {
    if (column > std::min(e.innerColumn, e.outerColumn) && column < std::max(e.innerColumn, e.outerColumn)) return true;
  }
  return false;
}

std::uint32_t HeadModel::skin(int row, int column, bool lowerSide) const {
  const std::size_t slot = static_cast<std::size_t>(row * (columns + 1) + column);
  if (lowerSide && column < columns && lowerCopies[slot] >= 0) return static_cast<std::uint32_t>(lowerCopies[slot]);
  return static_cast<std::uint32_t>(slot);
}

HeadModel buildHeadModel() {
  HeadModel m;
  layOut(m);
  addSkin(m);
  addCavity(m);
  for (int eye = 0; eye < 2; ++eye) {
    addEllipsoid(m, {.part = Part::Eyeball, .eye = eye}, m.eyes[static_cast<std::size_t>(eye)].centre,
                 dvec3(feature::kEyeRadius), 16, 24, {0.0625f, 0.9375f}, 0.058f, false);
  }
  addEllipsoid(m, {.part = Part::Tongue}, m.tongueCentre, m.tongueRadii, 10, 16, {0.3125f, 0.9375f}, 0.058f, true);
  std::vector<glm::vec3> rest(m.rest.begin(), m.rest.end());
  for (const glm::vec3& n : computeSmoothNormals(rest, m.indices)) m.restNormals.emplace_back(n);
  return m;
}

std::vector<dvec3> posedLids(const HeadModel& m, int eye, const LidPose& pose) {
  std::vector<dvec3> out = m.rest;
  LidPose lids[2] = {};
  lids[eye] = pose;
  for (std::size_t v = 0; v < m.roles.size(); ++v) {
    const VertexRole& r = m.roles[v];
    if (r.part != Part::Skin || r.eye != eye || r.row < 0) continue;
    if (lidTheta(m, eye, r.row, r.column, r.lower, pose) == lidTheta(m, eye, r.row, r.column, r.lower, {})) continue;
    out[v] = skinPoint(m, r.row, r.column, r.lower, lids);
  }
  return out;
}

}  // namespace sparsemorph::assets::head
