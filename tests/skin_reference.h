#pragma once
// The skinning tests' reference: the glTF 2.0 formulas ("Nodes and Hierarchy", "Animations",
// "Skins") written from the spec in double precision, the samples they pose, and a small glTF
// file the loader tests edit.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sparsemorph/scene/asset.h>
#include <sparsemorph/scene/skinning.h>
#include <sparsemorph/error.h>

#include "gltf_builder.h"
#include "sample_files.h"

namespace sparsemorph::test {

using Mat = std::array<double, 16>;  // column-major, as glTF

// ---- the reference: glTF 2.0 "Nodes and Hierarchy", "Animations", "Skins", by hand --------
inline Mat multiply(const Mat& a, const Mat& b) {
  Mat out{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      for (int k = 0; k < 4; ++k) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
    }
  }
  return out;
}

// T * R * S. `normalize` false uses the quaternion as it is, as a loader that skips normalizing
// would (the rotation then also scales by its squared length).
inline Mat trs(const double t[3], double x, double y, double z, double w, const double s[3], bool normalize = true) {
  if (normalize) {
    const double n = std::sqrt(x * x + y * y + z * z + w * w);
    x /= n, y /= n, z /= n, w /= n;
  }
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),  // column 0
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),  // column 1
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  Mat m{};
  for (int c = 0; c < 3; ++c) {
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[c * 3 + row] * s[c];
  }
  m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
  return m;
}

// A node channel at time t: LINEAR (slerp by the angle formula for rotations) or STEP, clamped.
inline std::array<double, 4> sample(const NodeTrack& track, double t) {
  const std::size_t n = track.path == NodePath::Rotation ? 4 : 3;
  const auto& k = track.times;
  std::size_t i = 0;
  while (i + 1 < k.size() && k[i + 1] <= t) ++i;
  auto at = [&](std::size_t key) {
    std::array<double, 4> v{0, 0, 0, 0};
    for (std::size_t c = 0; c < n; ++c) v[c] = track.values[key * n + c];
    return v;
  };
  std::array<double, 4> a = at(i);
  if (t > k.front() && i + 1 < k.size() && track.interpolation == Interpolation::Linear) {
    const std::array<double, 4> b = at(i + 1);
    const double s = (t - k[i]) / (k[i + 1] - k[i]);
    if (s == 0.0) return a;  // on a key: the key as stored (trs normalizes it, or not)
    if (n == 4) {
      double la = 0, lb = 0, d = 0;
      for (int c = 0; c < 4; ++c) la += a[c] * a[c], lb += b[c] * b[c];
      std::array<double, 4> bb = b;
      for (int c = 0; c < 4; ++c) a[c] /= std::sqrt(la), bb[c] /= std::sqrt(lb), d += a[c] * bb[c];
      if (d < 0) for (int c = 0; c < 4; ++c) bb[c] = -bb[c], d = -d;
      const double angle = std::acos(std::min(1.0, d));
      for (int c = 0; c < 4; ++c) {
        a[c] = angle < 1e-9 ? a[c] + s * (bb[c] - a[c])
                            : (std::sin((1 - s) * angle) * a[c] + std::sin(s * angle) * bb[c]) / std::sin(angle);
      }
    } else {
      for (int c = 0; c < 3; ++c) a[c] += s * (b[c] - a[c]);
    }
  }
  return a;
}

inline std::vector<Mat> referenceWorlds(const MorphAsset& asset, std::size_t animation, double time, bool normalize = true) {
  const std::size_t count = asset.sceneNodes.size();
  std::vector<Mat> local(count);
  for (std::size_t i = 0; i < count; ++i) {
    const SceneNode& node = asset.sceneNodes[i];
    double t[3] = {node.translation.x, node.translation.y, node.translation.z};
    double s[3] = {node.scale.x, node.scale.y, node.scale.z};
    std::array<double, 4> q = {node.rotation.x, node.rotation.y, node.rotation.z, node.rotation.w};
    if (animation < asset.animations.size()) {
      for (const NodeTrack& track : asset.animations[animation].nodeTracks) {
        if (track.node != i) continue;
        const auto v = sample(track, time);
        if (track.path == NodePath::Translation) t[0] = v[0], t[1] = v[1], t[2] = v[2];
        if (track.path == NodePath::Scale) s[0] = v[0], s[1] = v[1], s[2] = v[2];
        if (track.path == NodePath::Rotation) q = v;
      }
    }
    local[i] = trs(t, q[0], q[1], q[2], q[3], s, normalize);
    if (node.hasMatrix) for (int e = 0; e < 16; ++e) local[i][e] = node.matrix[e / 4][e % 4];
  }
  std::vector<Mat> world(count);
  for (std::size_t i = 0; i < count; ++i) {
    Mat m = local[i];
    for (int p = asset.sceneNodes[i].parent; p >= 0; p = asset.sceneNodes[static_cast<std::size_t>(p)].parent) {
      m = multiply(local[static_cast<std::size_t>(p)], m);
    }
    world[i] = m;
  }
  return world;
}

// Base + sum of weighted position deltas, then the weighted sum of the joints' matrices.
inline std::vector<std::array<double, 3>> referencePose(const MorphAsset& asset, const AssetNode& node, const AssetPrimitive& p,
                                                 const std::vector<float>& weights, const std::vector<Mat>& worlds) {
  const MorphMesh& g = p.geometry;
  std::vector<std::array<double, 3>> v(g.vertexCount());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {g.positions[i].x, g.positions[i].y, g.positions[i].z};
  for (std::size_t t = 0; t < g.targets.size(); ++t) {
    for (const auto& d : g.targets[t].deltas) {
      for (int c = 0; c < 3; ++c) v[d.vertex][c] += double(weights[t]) * d.position[c];
    }
  }
  const AssetSkin& skin = asset.skins.at(static_cast<std::size_t>(node.skin));
  std::vector<Mat> joints;
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    Mat ibm;
    for (int e = 0; e < 16; ++e) ibm[e] = skin.inverseBindMatrices[j][e / 4][e % 4];
    joints.push_back(multiply(worlds[skin.joints[j]], ibm));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::array<double, 3> out{0, 0, 0};
    for (std::uint32_t k = 0; k < p.skin.influences; ++k) {
      const double w = p.skin.weights[i * p.skin.influences + k];
      const Mat& m = joints[p.skin.joints[i * p.skin.influences + k]];
      for (int r = 0; r < 3; ++r) out[r] += w * (m[r] * v[i][0] + m[4 + r] * v[i][1] + m[8 + r] * v[i][2] + m[12 + r]);
    }
    v[i] = out;
  }
  return v;
}

// The library's pose of the first skinned node's first primitive, against the reference, as the
// largest distance over the bounding-box diagonal of the reference.
inline double poseError(const MorphAsset& asset, std::size_t animation, float time, const std::vector<float>& weights = {},
                 bool normalizeReference = true) {
  const AssetNode* node = nullptr;
  for (const AssetNode& n : asset.nodes) {  // with weights: the node whose mesh has that many targets
    const auto& primitives = asset.meshes[n.mesh].primitives;
    const bool fits = weights.empty() || (!primitives.empty() && primitives[0].geometry.targetCount() == weights.size());
    if (n.skin >= 0 && !node && fits) node = &n;
  }
  if (!node) throw Error("no skinned node");
  const AssetPrimitive& p = asset.meshes[node->mesh].primitives.at(0);
  std::vector<float> w = weights.empty() ? std::vector<float>(p.geometry.targetCount(), 0.0f) : weights;
  const auto expected = referencePose(asset, *node, p, w, referenceWorlds(asset, animation, time, normalizeReference));
  std::vector<MorphVertex> actual(p.geometry.vertexCount());
  for (std::size_t i = 0; i < actual.size(); ++i) {
    glm::vec3 q = p.geometry.positions[i];
    for (std::size_t t = 0; t < p.geometry.targets.size(); ++t) {
      for (const auto& d : p.geometry.targets[t].deltas) if (d.vertex == i) q += w[t] * d.position;
    }
    actual[i] = {{q.x, q.y, q.z}, {p.geometry.normals[i].x, p.geometry.normals[i].y, p.geometry.normals[i].z}};
  }
  skinVertices(actual, p.skin, skinMatrices(asset, static_cast<std::size_t>(node->skin), poseNodes(asset, animation, time)));
  double worst = 0, lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (std::size_t i = 0; i < actual.size(); ++i) {
    double d2 = 0;
    for (int c = 0; c < 3; ++c) {
      d2 += std::pow(actual[i].position[c] - expected[i][c], 2);
      lo[c] = std::min(lo[c], expected[i][c]), hi[c] = std::max(hi[c], expected[i][c]);
    }
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst / std::sqrt(std::pow(hi[0] - lo[0], 2) + std::pow(hi[1] - lo[1], 2) + std::pow(hi[2] - lo[2], 2));
}

inline MorphAsset sample(const char* relative) { return loadGltf(test::kSamples / relative); }

inline std::size_t animationNamed(const MorphAsset& asset, const std::string& name) {
  for (std::size_t a = 0; a < asset.animations.size(); ++a) if (asset.animations[a].name == name) return a;
  throw Error("no animation " + name);
}


// A glTF with five positions drawn as a strip, a fan and points, and a skin of two joints.
inline nlohmann::json modesFile(std::vector<unsigned char>& buffer) {
  test::appendFloats(buffer, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0});
  buffer.insert(buffer.end(), {5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});  // JOINTS_0 u8
  test::appendFloats(buffer, {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});  // WEIGHTS_0
  const nlohmann::json attributes = {{"POSITION", 0}};
  return {{"asset", {{"version", "2.0"}}},
          {"scenes", {{{"nodes", {0}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"meshes", {{{"primitives", {{{"attributes", attributes}, {"mode", 5}},
                                       {{"attributes", attributes}, {"mode", 6}},
                                       {{"attributes", attributes}, {"mode", 0}}}}}}},
          {"buffers", {{{"byteLength", buffer.size()}, {"uri", test::dataUri(buffer)}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 60}},
                           {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 20}},
                           {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 80}}}},
          {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 5}, {"type", "VEC3"},
                          {"min", {0, 0, 0}}, {"max", {2, 1, 0}}},
                         {{"bufferView", 1}, {"componentType", 5121}, {"count", 5}, {"type", "VEC4"}},
                         {{"bufferView", 2}, {"componentType", 5126}, {"count", 5}, {"type", "VEC4"}}}}};
}


}  // namespace sparsemorph::test
