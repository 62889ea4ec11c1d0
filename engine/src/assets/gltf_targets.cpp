// Morph targets of glTF primitives, read straight into sparse deltas (glTF 2.0 "Morph Targets":
// POSITION, NORMAL and TANGENT deltas, VEC3; sparse accessors substitute listed elements).
#include <algorithm>
#include <utility>

#include "assets/gltf_scene.h"
#include "sparsemorph/assets/load_asset.h"

namespace sparsemorph::gltf {
namespace {

using ElementDeltas = std::vector<std::pair<std::uint32_t, glm::vec3>>;

// The change of the smooth normal under a target's position deltas, at the vertices where it
// changes: for targets without NORMAL deltas (`derived` says so).
ElementDeltas derivedNormalDeltas(const MorphMesh& mesh, const ElementDeltas& dp,
                                  const std::function<const std::vector<glm::vec3>&()>& smoothBase) {
  std::vector<glm::vec3> morphed = mesh.positions;
  for (const auto& [v, d] : dp) morphed[v] += d;
  const std::vector<glm::vec3> after = computeSmoothNormals(morphed, mesh.indices);
  const std::vector<glm::vec3>& before = smoothBase();
  ElementDeltas dn;
  for (std::uint32_t v = 0; v < after.size(); ++v) {
    const glm::vec3 d = after[v] - before[v];
    if (d.x != 0.0f || d.y != 0.0f || d.z != 0.0f) dn.emplace_back(v, d);
  }
  return dn;
}

// The target's deltas by vertex: the union of the moved vertices of its attributes, in order.
std::vector<SparseDelta> mergeDeltas(const ElementDeltas& dp, const ElementDeltas& dn, const ElementDeltas& dt) {
  std::vector<SparseDelta> out;
  out.reserve(std::max({dp.size(), dn.size(), dt.size()}));
  std::size_t i = 0, j = 0, k = 0;
  while (i < dp.size() || j < dn.size() || k < dt.size()) {
    std::uint32_t v = UINT32_MAX;
    if (i < dp.size()) v = std::min(v, dp[i].first);
    if (j < dn.size()) v = std::min(v, dn[j].first);
    if (k < dt.size()) v = std::min(v, dt[k].first);
    SparseDelta d{v, glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)};
    if (i < dp.size() && dp[i].first == v) d.position = dp[i++].second;
    if (j < dn.size() && dn[j].first == v) d.normal = dn[j++].second;
    if (k < dt.size() && dt[k].first == v) d.tangent = dt[k++].second;
    out.push_back(d);
  }
  return out;
}

}  // namespace

// Counts of an attribute accessor must equal the primitive's vertex count.
void checkCountOf(const GltfReader& reader, int index, const std::string& role, std::size_t vertices) {
  const std::size_t n = reader.count(index, role);
  if (n != vertices) {
    reader.fail(GltfReader::label(index, role) + " has " + std::to_string(n) + " elements but the primitive has " +
                std::to_string(vertices) + " vertices");
  }
}

int attributeIndex(const std::map<std::string, int>& map, const char* name) {
  const auto it = map.find(name);
  return it == map.end() ? -1 : it->second;
}

MorphTarget loadMorphTarget(const GltfReader& reader, const std::map<std::string, int>& attributes,
                            const std::string& role, const std::string& name, const MorphMesh& mesh,
                            const std::function<const std::vector<glm::vec3>&()>& smoothBase, bool& derived) {
  const std::size_t vertices = mesh.positions.size();
  const int pi = attributeIndex(attributes, "POSITION");
  const int ni = attributeIndex(attributes, "NORMAL");
  ElementDeltas dp, dn, dt;
  if (pi >= 0) {
    checkCountOf(reader, pi, role + " POSITION", vertices);
    dp = reader.readNonzeroVec3(pi, role + " POSITION");
  }
  if (ni >= 0) {
    checkCountOf(reader, ni, role + " NORMAL", vertices);
    dn = reader.readNonzeroVec3(ni, role + " NORMAL");
  } else if (pi >= 0) {
    dn = derivedNormalDeltas(mesh, dp, smoothBase);
    derived = true;
  }
  // Tangent deltas are VEC3 (spec, "Morph Targets"); they apply when the base has tangents.
  if (const int ti = attributeIndex(attributes, "TANGENT"); ti >= 0) {
    checkCountOf(reader, ti, role + " TANGENT", vertices);
    ElementDeltas tangents = reader.readNonzeroVec3(ti, role + " TANGENT");
    if (!mesh.tangents.empty()) dt = std::move(tangents);
  }
  MorphTarget target;
  target.name = name;
  target.deltas = mergeDeltas(dp, dn, dt);
  return target;
}

}  // namespace sparsemorph::gltf
