// Dense target data -> sparse targets.
#include <cmath>
#include <sstream>

#include "sparsemorph/error.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {
namespace {

std::string targetWhere(const SparseBuildOptions& options, const std::string& name) {
  return (options.source.empty() ? std::string("mesh") : std::string(options.source)) + ": target '" + name + "'";
}

void checkFinite(const glm::vec3& v, const std::string& where, const char* what, std::size_t vertex) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(v[c])) {
      std::ostringstream s;
      s << where << ": " << what << " of vertex " << vertex << " has component " << c << " = " << v[c];
      throw Error(s.str());
    }
  }
}

bool moves(const glm::vec3& v, float threshold) {
  return std::fabs(v.x) > threshold || std::fabs(v.y) > threshold || std::fabs(v.z) > threshold;
}

}  // namespace

MorphTarget sparseTargetFromDeltas(std::string name, std::uint32_t baseVertexCount,
                                   std::span<const glm::vec3> positionDeltas, std::span<const glm::vec3> normalDeltas,
                                   const SparseBuildOptions& options, std::span<const glm::vec3> tangentDeltas) {
  const std::string where = targetWhere(options, name);
  if (positionDeltas.size() != baseVertexCount) {
    throw Error(where + " has " + std::to_string(positionDeltas.size()) + " vertices but the base mesh has " +
                std::to_string(baseVertexCount));
  }
  if (!normalDeltas.empty() && normalDeltas.size() != baseVertexCount) {
    throw Error(where + " has " + std::to_string(normalDeltas.size()) + " normals but the base mesh has " +
                std::to_string(baseVertexCount) + " vertices");
  }
  if (!tangentDeltas.empty() && tangentDeltas.size() != baseVertexCount) {
    throw Error(where + " has " + std::to_string(tangentDeltas.size()) + " tangents but the base mesh has " +
                std::to_string(baseVertexCount) + " vertices");
  }
  if (!(options.threshold >= 0.0f)) throw Error(where + ": the threshold must be >= 0");
  MorphTarget target;
  target.name = std::move(name);
  for (std::uint32_t v = 0; v < baseVertexCount; ++v) {
    const glm::vec3 dp = positionDeltas[v];
    const glm::vec3 dn = normalDeltas.empty() ? glm::vec3(0.0f) : normalDeltas[v];
    checkFinite(dp, where, "position delta", v);
    const glm::vec3 dt = tangentDeltas.empty() ? glm::vec3(0.0f) : tangentDeltas[v];
    checkFinite(dn, where, "normal delta", v);
    checkFinite(dt, where, "tangent delta", v);
    if (moves(dp, options.threshold) || moves(dn, options.threshold) || moves(dt, options.threshold)) {
      target.deltas.push_back({v, dp, dn, dt});
    }
  }
  return target;
}

MorphTarget sparseTargetFromShape(std::string name, const MorphMesh& base, std::span<const glm::vec3> targetPositions,
                                  std::span<const glm::vec3> targetNormals, const SparseBuildOptions& options) {
  const std::uint32_t count = base.vertexCount();
  const std::string where = targetWhere(options, name);
  if (targetPositions.size() != count) {
    throw Error(where + " has " + std::to_string(targetPositions.size()) + " vertices but the base mesh has " +
                std::to_string(count));
  }
  if (!targetNormals.empty() && (targetNormals.size() != count || base.normals.size() != count)) {
    throw Error(where + " has " + std::to_string(targetNormals.size()) + " normals but the base mesh has " +
                std::to_string(base.normals.size()) + " normals for " + std::to_string(count) + " vertices");
  }
  std::vector<glm::vec3> dp(count);
  std::vector<glm::vec3> dn(targetNormals.empty() ? 0 : count);
  for (std::uint32_t v = 0; v < count; ++v) {
    dp[v] = targetPositions[v] - base.positions[v];
    if (!dn.empty()) dn[v] = targetNormals[v] - base.normals[v];
  }
  return sparseTargetFromDeltas(std::move(name), count, dp, dn, options);
}

}  // namespace sparsemorph
