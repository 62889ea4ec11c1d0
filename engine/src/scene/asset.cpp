// The asset data model's own rules: which nodes draw, pruning every primitive, node transforms.
#include "sparsemorph/scene/asset.h"

#include <algorithm>

#include <glm/gtc/matrix_transform.hpp>

namespace sparsemorph {

std::size_t MorphAsset::primitiveCount() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.primitives.size();
  return n;
}

glm::mat4 localTransform(const SceneNode& node) {
  if (node.hasMatrix) return node.matrix;
  glm::mat4 m = glm::translate(glm::mat4(1.0f), node.translation);
  m *= glm::mat4_cast(glm::normalize(node.rotation));
  return glm::scale(m, node.scale);
}

PruneReport pruneSmallDeltas(MorphAsset& asset, const DeltaEpsilon& epsilon) {
  PruneReport total;
  for (AssetMesh& mesh : asset.meshes) {
    for (AssetPrimitive& prim : mesh.primitives) {
      const PruneReport r = pruneSmallDeltas(prim.geometry, epsilon);
      total.examined += r.examined;
      total.dropped += r.dropped;
      total.positionEpsilon = std::max(total.positionEpsilon, r.positionEpsilon);
      total.directionEpsilon = std::max(total.directionEpsilon, r.directionEpsilon);
      total.maxPositionError = std::max(total.maxPositionError, r.maxPositionError);
      total.maxNormalError = std::max(total.maxNormalError, r.maxNormalError);
    }
  }
  return total;
}

std::vector<AssetNode> drawnNodes(const MorphAsset& asset) {
  std::vector<AssetNode> nodes = asset.nodes;
  if (nodes.empty()) {
    for (std::uint32_t m = 0; m < asset.meshes.size(); ++m) {
      AssetNode n;
      n.mesh = m;
      nodes.push_back(n);
    }
  }
  return nodes;
}

}  // namespace sparsemorph
