// Validation of the CPU data model. Every message starts with the mesh's name (its file).
#include "sparsemorph/morph/morph_mesh.h"

#include <cmath>
#include <sstream>

#include "sparsemorph/error.h"

namespace sparsemorph {
namespace {

std::string label(const MorphMesh& mesh) { return mesh.name.empty() ? std::string("mesh") : mesh.name; }

std::string targetLabel(const MorphMesh& mesh, std::size_t t) {
  return label(mesh) + ": target " + std::to_string(t) + " '" + mesh.targets[t].name + "'";
}

bool usable(float v) { return std::isfinite(v) && std::fabs(v) <= MeshLimits::maxAbsValue; }

template <typename Vec>
void checkValues(const std::vector<Vec>& values, const std::string& where, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (int c = 0; c < Vec::length(); ++c) {
      if (!usable(values[i][c])) {
        std::ostringstream s;
        s << where << ": " << what << " of vertex " << i << " has component " << c << " = " << values[i][c]
          << " (NaN, Inf and |value| > " << MeshLimits::maxAbsValue << " are refused)";
        throw Error(s.str());
      }
    }
  }
}

void checkDelta(const MorphMesh& mesh, std::size_t t, std::size_t d, const glm::vec3& v, const char* what) {
  for (int c = 0; c < 3; ++c) {
    if (!usable(v[c])) {
      std::ostringstream s;
      s << targetLabel(mesh, t) << ": delta " << d << " (vertex " << mesh.targets[t].deltas[d].vertex << ") has "
        << what << " component " << c << " = " << v[c] << " (NaN, Inf and |value| > " << MeshLimits::maxAbsValue
        << " are refused)";
      throw Error(s.str());
    }
  }
}

}  // namespace

std::uint64_t MorphMesh::totalDeltaCount() const {
  std::uint64_t total = 0;
  for (const auto& t : targets) total += t.deltas.size();
  return total;
}

void checkMeshCounts(std::string_view source, std::uint64_t vertices, std::uint64_t targets,
                     std::uint64_t totalDeltas) {
  const std::string where = source.empty() ? std::string("mesh") : std::string(source);
  if (vertices == 0) throw Error(where + ": the base mesh has no vertices");
  if (vertices > MeshLimits::maxVertices) {
    throw Error(where + ": " + std::to_string(vertices) + " vertices exceed the limit of " +
                std::to_string(MeshLimits::maxVertices));
  }
  if (targets > MeshLimits::maxTargets) {
    throw Error(where + ": " + std::to_string(targets) + " targets exceed the limit of " +
                std::to_string(MeshLimits::maxTargets));
  }
  if (totalDeltas > MeshLimits::maxTotalDeltas) {
    throw Error(where + ": " + std::to_string(totalDeltas) + " deltas in all exceed the limit of " +
                std::to_string(MeshLimits::maxTotalDeltas) + " (16-byte records indexed in 32 bits)");
  }
}

void validate(const MorphMesh& mesh) {
  const std::string where = label(mesh);
  const std::size_t vertices = mesh.positions.size();
  checkMeshCounts(where, vertices, mesh.targets.size(), mesh.totalDeltaCount());
  if (mesh.normals.size() != vertices) {
    throw Error(where + ": the base mesh has " + std::to_string(vertices) + " positions but " +
                std::to_string(mesh.normals.size()) + " normals");
  }
  if (!mesh.uvs.empty() && mesh.uvs.size() != vertices) {
    throw Error(where + ": the base mesh has " + std::to_string(vertices) + " positions but " +
                std::to_string(mesh.uvs.size()) + " uvs");
  }
  if (!mesh.tangents.empty() && mesh.tangents.size() != vertices) {
    throw Error(where + ": the base mesh has " + std::to_string(vertices) + " positions but " +
                std::to_string(mesh.tangents.size()) + " tangents");
  }
  checkValues(mesh.positions, where, "position");
  checkValues(mesh.tangents, where, "tangent");
  checkValues(mesh.normals, where, "normal");
  checkValues(mesh.uvs, where, "uv");
  if (mesh.indices.size() % 3 != 0) {
    throw Error(where + ": " + std::to_string(mesh.indices.size()) + " indices is not a whole number of triangles");
  }
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    if (mesh.indices[i] >= vertices) {
      throw Error(where + ": index " + std::to_string(i) + " is " + std::to_string(mesh.indices[i]) +
                  ", but the mesh has " + std::to_string(vertices) + " vertices");
    }
  }
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    const auto& deltas = mesh.targets[t].deltas;
    if (deltas.size() > vertices) {
      throw Error(targetLabel(mesh, t) + ": " + std::to_string(deltas.size()) + " deltas but the base mesh has only " +
                  std::to_string(vertices) + " vertices");
    }
    for (std::size_t d = 0; d < deltas.size(); ++d) {
      const std::uint32_t v = deltas[d].vertex;
      if (v >= vertices) {
        throw Error(targetLabel(mesh, t) + ": delta " + std::to_string(d) + " has vertex index " + std::to_string(v) +
                    ", but the base mesh has " + std::to_string(vertices) + " vertices");
      }
      if (d > 0 && v == deltas[d - 1].vertex) {
        throw Error(targetLabel(mesh, t) + ": vertex " + std::to_string(v) + " appears twice (deltas " +
                    std::to_string(d - 1) + " and " + std::to_string(d) + ")");
      }
      if (d > 0 && v < deltas[d - 1].vertex) {
        throw Error(targetLabel(mesh, t) + ": deltas are not sorted by vertex index (delta " + std::to_string(d) +
                    " has vertex " + std::to_string(v) + " after vertex " + std::to_string(deltas[d - 1].vertex) + ")");
      }
      checkDelta(mesh, t, d, deltas[d].position, "position");
      checkDelta(mesh, t, d, deltas[d].normal, "normal");
      checkDelta(mesh, t, d, deltas[d].tangent, "tangent");
    }
  }
}

}  // namespace sparsemorph
