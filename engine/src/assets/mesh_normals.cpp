// Smooth normals for meshes and target shapes that come without them.
#include <cstring>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "sparsemorph/assets/load_asset.h"

namespace sparsemorph {
namespace {

struct PositionKey {
  std::uint32_t bits[3];
  bool operator==(const PositionKey& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    return (std::size_t(k.bits[0]) * 73856093u) ^ (std::size_t(k.bits[1]) * 19349663u) ^
           (std::size_t(k.bits[2]) * 83492791u);
  }
};

}  // namespace

std::vector<glm::vec3> computeSmoothNormals(std::span<const glm::vec3> positions,
                                            std::span<const std::uint32_t> indices) {
  const std::size_t n = positions.size();
  // Weld bit-identical positions: every vertex maps to the first vertex at its position.
  std::vector<std::uint32_t> weld(n);
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> first;
  first.reserve(n);
  for (std::size_t v = 0; v < n; ++v) {
    PositionKey key;
    std::memcpy(key.bits, &positions[v], sizeof key.bits);
    weld[v] = first.try_emplace(key, static_cast<std::uint32_t>(v)).first->second;
  }
  std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
  const std::size_t triangles = indices.empty() ? n / 3 : indices.size() / 3;
  for (std::size_t t = 0; t < triangles; ++t) {
    std::uint32_t i[3];
    for (int k = 0; k < 3; ++k) {
      i[k] = indices.empty() ? static_cast<std::uint32_t>(3 * t + k) : indices[3 * t + k];
    }
    if (i[0] >= n || i[1] >= n || i[2] >= n) continue;  // validate() reports bad indices
    const glm::dvec3 a(positions[i[0]]), b(positions[i[1]]), c(positions[i[2]]);
    const glm::dvec3 face = glm::cross(b - a, c - a);  // length = twice the area: area weighting
    for (int k = 0; k < 3; ++k) sum[weld[i[k]]] += face;
  }
  std::vector<glm::vec3> normals(n);
  for (std::size_t v = 0; v < n; ++v) {
    const glm::dvec3 s = sum[weld[v]];
    const double len = glm::length(s);
    normals[v] = len > 0.0 ? glm::vec3(s / len) : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return normals;
}

}  // namespace sparsemorph
