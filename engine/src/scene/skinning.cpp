// Node animation, joint matrices and linear blend skinning on the host (glTF 2.0 specification,
// "Animations", Appendix C "Interpolation", and "Skins").
#include "sparsemorph/scene/skinning.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include "sparsemorph/error.h"

namespace sparsemorph {
namespace {

glm::vec4 key(const NodeTrack& track, std::size_t k, int part) {  // part: 0 in-tangent, 1 value, 2 out-tangent
  const std::size_t n = track.path == NodePath::Rotation ? 4 : 3;
  const std::size_t at = (track.interpolation == Interpolation::CubicSpline ? 3 * k + static_cast<std::size_t>(part) : k) * n;
  return {track.values[at], track.values[at + 1], track.values[at + 2], n == 4 ? track.values[at + 3] : 0.0f};
}

glm::vec4 normalizedRotation(const NodeTrack& track, glm::vec4 v) {
  if (track.path != NodePath::Rotation) return v;
  const float length = glm::length(v);
  return length > 0.0f ? v / length : glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
}

glm::vec4 slerp(const glm::vec4& a, glm::vec4 b, float s) {  // x y z w, shortest path
  const glm::quat qa(a.w, a.x, a.y, a.z);
  glm::quat qb(b.w, b.x, b.y, b.z);
  if (glm::dot(qa, qb) < 0.0f) qb = -qb;
  const glm::quat q = glm::slerp(qa, qb, s);
  return {q.x, q.y, q.z, q.w};
}

}  // namespace

glm::vec4 sampleNodeTrack(const NodeTrack& track, float time) {
  const std::size_t keys = track.times.size();
  if (keys == 0) return track.path == NodePath::Scale ? glm::vec4(1.0f) : glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  const std::size_t perKey = (track.path == NodePath::Rotation ? 4u : 3u) * (track.interpolation == Interpolation::CubicSpline ? 3u : 1u);
  if (track.values.size() != perKey * keys) {
    throw Error("sampleNodeTrack: " + std::to_string(track.values.size()) + " values for " + std::to_string(keys) +
                " keyframes of " + std::to_string(perKey));
  }
  if (!(time > track.times.front())) return normalizedRotation(track, key(track, 0, 1));  // also NaN
  if (time >= track.times.back()) return normalizedRotation(track, key(track, keys - 1, 1));
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(track.times.begin(), track.times.end(), time) - track.times.begin()) - 1;
  const float td = track.times[k + 1] - track.times[k];
  const float s = (time - track.times[k]) / td;
  switch (track.interpolation) {
    case Interpolation::Step: return normalizedRotation(track, key(track, k, 1));  // an exact key time takes that key
    case Interpolation::Linear:
      if (track.path == NodePath::Rotation) {
        return slerp(normalizedRotation(track, key(track, k, 1)), normalizedRotation(track, key(track, k + 1, 1)), s);
      }
      return key(track, k, 1) + s * (key(track, k + 1, 1) - key(track, k, 1));
    case Interpolation::CubicSpline: {
      const float s2 = s * s, s3 = s2 * s;
      const glm::vec4 p = (2 * s3 - 3 * s2 + 1) * key(track, k, 1) + td * (s3 - 2 * s2 + s) * key(track, k, 2) +
                          (-2 * s3 + 3 * s2) * key(track, k + 1, 1) + td * (s3 - s2) * key(track, k + 1, 0);
      return normalizedRotation(track, p);
    }
  }
  return key(track, k, 1);
}

std::vector<glm::mat4> poseNodes(const MorphAsset& asset, std::size_t animation, float time) {
  std::vector<SceneNode> local = asset.sceneNodes;
  if (animation < asset.animations.size()) {
    for (const NodeTrack& track : asset.animations[animation].nodeTracks) {
      if (track.node >= local.size()) continue;
      const glm::vec4 v = sampleNodeTrack(track, time);
      SceneNode& node = local[track.node];
      switch (track.path) {
        case NodePath::Translation: node.translation = glm::vec3(v); break;
        case NodePath::Rotation: node.rotation = glm::quat(v.w, v.x, v.y, v.z); break;
        case NodePath::Scale: node.scale = glm::vec3(v); break;
      }
    }
  }
  std::vector<glm::mat4> world(local.size(), glm::mat4(1.0f));
  std::vector<std::uint8_t> done(local.size(), 0);
  for (std::size_t n = 0; n < local.size(); ++n) {
    std::vector<std::size_t> chain;  // n and its ancestors not yet posed, the root-most last
    for (int p = static_cast<int>(n); p >= 0 && !done[static_cast<std::size_t>(p)] && chain.size() <= local.size();
         p = local[static_cast<std::size_t>(p)].parent) {
      chain.push_back(static_cast<std::size_t>(p));
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int parent = local[*it].parent;
      world[*it] = (parent >= 0 ? world[static_cast<std::size_t>(parent)] : glm::mat4(1.0f)) * localTransform(local[*it]);
      done[*it] = 1;
    }
  }
  return world;
}

std::vector<glm::mat4> skinMatrices(const MorphAsset& asset, std::size_t skin, std::span<const glm::mat4> nodeWorlds) {
  if (skin >= asset.skins.size()) throw Error(asset.source + ": skin " + std::to_string(skin) + " does not exist");
  const AssetSkin& s = asset.skins[skin];
  std::vector<glm::mat4> out;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    if (s.joints[j] >= nodeWorlds.size()) throw Error(asset.source + ": skin " + std::to_string(skin) + " joint node past the nodes");
    out.push_back(nodeWorlds[s.joints[j]] * s.inverseBindMatrices[j]);
  }
  return out;
}

namespace {

// Vertex v's blended joint matrix; the identity when no weight is set (invalid glTF: left where it is).
glm::mat4 blendedMatrix(const SkinWeights& skin, std::size_t v, std::span<const glm::mat4> joints, const char* where) {
  glm::mat4 m(0.0f);
  bool follows = false;
  for (std::uint32_t k = 0; k < skin.influences; ++k) {
    const float w = skin.weights[v * skin.influences + k];
    if (w == 0.0f) continue;
    follows = true;
    const std::uint16_t j = skin.joints[v * skin.influences + k];
    if (j >= joints.size()) {
      throw Error(std::string(where) + ": vertex " + std::to_string(v) + " names joint " + std::to_string(j) + " of " +
                  std::to_string(joints.size()));
    }
    m += w * joints[j];
  }
  return follows ? m : glm::mat4(1.0f);
}

// Renormalized; a degenerate or non-finite result keeps the direction it had.
glm::vec3 renormalized(glm::vec3 d, glm::vec3 fallback) {
  const float length = glm::length(d);
  return length > 0.0f && std::isfinite(length) ? d / length : fallback;
}

}  // namespace

void skinVertices(std::span<MorphVertex> vertices, const SkinWeights& skin, std::span<const glm::mat4> joints) {
  checkSkinCoverage(skin, static_cast<std::uint32_t>(vertices.size()), "skinVertices");
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const glm::mat4 m = blendedMatrix(skin, v, joints, "skinVertices");
    MorphVertex& out = vertices[v];
    const glm::vec4 p = m * glm::vec4(out.position[0], out.position[1], out.position[2], 1.0f);
    const glm::vec3 normal(out.normal[0], out.normal[1], out.normal[2]);
    const glm::vec3 n = renormalized(glm::inverseTranspose(glm::mat3(m)) * normal, normal);
    for (int c = 0; c < 3; ++c) {
      out.position[c] = p[c];
      out.normal[c] = n[c];
    }
  }
}

void skinTangents(std::span<glm::vec4> tangents, const SkinWeights& skin, std::span<const glm::mat4> joints) {
  checkSkinCoverage(skin, static_cast<std::uint32_t>(tangents.size()), "skinTangents");
  for (std::size_t v = 0; v < tangents.size(); ++v) {
    const glm::mat4 m = blendedMatrix(skin, v, joints, "skinTangents");
    const glm::vec3 t(tangents[v]);
    tangents[v] = glm::vec4(renormalized(glm::mat3(m) * t, t), tangents[v].w);
  }
}

void skinAssetPose(const MorphAsset& asset, std::vector<std::vector<MorphVertex>>& pose, std::span<const glm::mat4> nodeWorlds) {
  std::size_t at = 0;
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    const AssetNode* drawer = nullptr;
    for (const AssetNode& node : asset.nodes) {
      if (node.mesh == m) {
        drawer = &node;
        break;
      }
    }
    for (const AssetPrimitive& p : asset.meshes[m].primitives) {
      if (at >= pose.size()) throw Error(asset.source + ": the pose has fewer primitives than the asset");
      if (drawer && drawer->skin >= 0 && !p.skin.empty()) {
        skinVertices(pose[at], p.skin, skinMatrices(asset, static_cast<std::size_t>(drawer->skin), nodeWorlds));
      }
      ++at;
    }
  }
}

}  // namespace sparsemorph
