// Procedural test meshes: a lat-long sphere and localized band-shaped targets.
#include "sparsemorph/morph/procedural_mesh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "sparsemorph/error.h"

namespace sparsemorph {
namespace {

// SplitMix64: tiny, and the same sequence on every platform (std distributions are not).
struct Random {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(uniform() * n); }
};

}  // namespace

// Each target moves one contiguous band of `perTarget` vertices with a smooth bump along the
// normal (and a matching normal and tangent change), at a seeded random start.
std::uint32_t bandLength(double density, std::uint32_t n) {
  return static_cast<std::uint32_t>(std::clamp<double>(std::round(density * n), 1.0, static_cast<double>(n)));
}

void addBandTargets(MorphMesh& mesh, const ProceduralParams& params) {
  const std::uint32_t n = mesh.vertexCount();
  Random rng{params.seed * 0x2545F4914F6CDD1Dull + 17};
  // Per-target densities from their own stream, so that meshes without a range stay as they were.
  Random densities{params.seed * 0x9E3779B97F4A7C15ull + 5};
  mesh.targets.reserve(params.targets);
  for (std::uint32_t t = 0; t < params.targets; ++t) {
    const std::uint32_t perTarget =
        params.densityMax > params.density
            ? bandLength(densities.uniform(params.density, params.densityMax), n)
            : bandLength(params.density, n);
    MorphTarget target;
    target.name = "target_" + std::to_string(t);
    const std::uint32_t start = rng.below(n);
    const double amplitude = rng.uniform(0.02, 0.2) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
    const glm::dvec3 drift(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    target.deltas.reserve(perTarget);
    for (std::uint32_t k = 0; k < perTarget; ++k) {
      const std::uint32_t v = (start + k) % n;
      // A smooth bump over the band: zero-ish at its ends, largest in the middle.
      const double s = (k + 0.5) / perTarget;
      const double bump = std::sin(std::numbers::pi * s);
      const glm::dvec3 normal(mesh.normals[v]);
      const glm::dvec3 dp = amplitude * bump * (normal + drift);
      SparseDelta delta;
      delta.vertex = v;
      delta.position = glm::vec3(dp);
      if (params.normalDeltas) {
        const glm::dvec3 tilted = glm::normalize(normal + 0.5 * bump * drift);
        delta.normal = glm::vec3(tilted - normal);
      }
      if (params.tangents) {
        const glm::dvec3 tangent(mesh.tangents[v]);
        delta.tangent = glm::vec3(glm::normalize(tangent + 0.4 * bump * drift) - tangent);
      }
      target.deltas.push_back(delta);
    }
    // The band may wrap around the end of the index range: restore vertex order.
    std::sort(target.deltas.begin(), target.deltas.end(),
              [](const SparseDelta& a, const SparseDelta& b) { return a.vertex < b.vertex; });
    mesh.targets.push_back(std::move(target));
  }
}

MorphMesh makeProceduralMesh(const ProceduralParams& params) {
  if (params.vertices == 0) throw Error("procedural mesh: vertices must be at least 1");
  if (params.vertices > MeshLimits::maxVertices) {
    throw Error("procedural mesh: vertices must be at most " + std::to_string(MeshLimits::maxVertices));
  }
  if (params.targets > MeshLimits::maxTargets) {
    throw Error("procedural mesh: targets must be at most " + std::to_string(MeshLimits::maxTargets));
  }
  if (!(params.density > 0.0 && params.density <= 1.0)) {
    throw Error("procedural mesh: density must be in (0, 1]");
  }
  const std::uint32_t n = params.vertices;
  if (params.densityMax != 0.0 && !(params.densityMax >= params.density && params.densityMax <= 1.0)) {
    throw Error("procedural mesh: densityMax must be 0 or in [density, 1]");
  }
  const std::uint32_t perTarget = bandLength(std::max(params.density, params.densityMax), n);  // the most
  if (static_cast<std::uint64_t>(perTarget) * params.targets > MeshLimits::maxTotalDeltas) {
    throw Error("procedural mesh: targets x density x vertices exceeds the delta limit of " +
                std::to_string(MeshLimits::maxTotalDeltas));
  }

  MorphMesh mesh;
  mesh.name = "procedural(vertices=" + std::to_string(n) + ",targets=" + std::to_string(params.targets) +
              ",density=" + std::to_string(params.density) + ",seed=" + std::to_string(params.seed) + ")";
  const auto cols = static_cast<std::uint32_t>(std::max(1.0, std::ceil(std::sqrt(2.0 * n))));
  const std::uint32_t rows = (n + cols - 1) / cols;
  mesh.positions.resize(n);
  mesh.normals.resize(n);
  mesh.uvs.resize(n);
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint32_t r = v / cols;
    const std::uint32_t c = v % cols;
    const double theta = std::numbers::pi * (r + 0.5) / std::max(rows, 1u);
    const double phi = 2.0 * std::numbers::pi * c / cols;
    const glm::dvec3 p(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
    mesh.positions[v] = glm::vec3(p);
    mesh.normals[v] = glm::vec3(glm::normalize(p));
    mesh.uvs[v] = glm::vec2(static_cast<float>(c) / static_cast<float>(cols),
                            static_cast<float>(r) / static_cast<float>(std::max(rows, 1u)));
  }
  // Tangents along the parallels (d/d phi), w = +1.
  auto tangentOf = [](const glm::dvec3& normal) {
    const glm::dvec3 t(-normal.z, 0.0, normal.x);
    const double len = std::sqrt(t.x * t.x + t.z * t.z);
    return len > 1e-9 ? t / len : glm::dvec3(1.0, 0.0, 0.0);
  };
  if (params.tangents) {
    mesh.tangents.resize(n);
    for (std::uint32_t v = 0; v < n; ++v) mesh.tangents[v] = glm::vec4(glm::vec3(tangentOf(glm::dvec3(mesh.normals[v]))), 1.0f);
  }
  for (std::uint32_t r = 0; r + 1 < rows; ++r) {
    for (std::uint32_t c = 0; c < cols; ++c) {
      const std::uint32_t a = r * cols + c;
      const std::uint32_t b = r * cols + (c + 1) % cols;
      const std::uint32_t d = a + cols;
      const std::uint32_t e = b + cols;
      if (d >= n || e >= n) continue;
      mesh.indices.insert(mesh.indices.end(), {a, d, b, b, d, e});
    }
  }

  addBandTargets(mesh, params);
  return mesh;
}

std::vector<float> makeRandomWeights(std::uint32_t targetCount, std::uint32_t active, std::uint64_t seed,
                                     float minWeight, float maxWeight) {
  std::vector<float> weights(targetCount, 0.0f);
  active = std::min(active, targetCount);
  Random rng{seed * 0x9E3779B97F4A7C15ull + 3};
  // Partial Fisher-Yates: the first `active` entries of a shuffled index list.
  std::vector<std::uint32_t> order(targetCount);
  for (std::uint32_t i = 0; i < targetCount; ++i) order[i] = i;
  for (std::uint32_t i = 0; i < active; ++i) {
    std::swap(order[i], order[i + rng.below(targetCount - i)]);
    float w = static_cast<float>(rng.uniform(minWeight, maxWeight));
    if (std::fabs(w) < 1e-3f) w = w < 0.0f ? -1e-3f : 1e-3f;
    weights[order[i]] = w;
  }
  return weights;
}

}  // namespace sparsemorph
