// The scene half of the glTF loader: nodes, skins, JOINTS/WEIGHTS and node animation channels
// (glTF 2.0 specification, "Nodes and Hierarchy", "Skins", "Animations").
#include "assets/gltf_scene.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace sparsemorph::gltf {
namespace {

std::string nodeLabel(std::size_t n) { return "node " + std::to_string(n); }

SceneNode sceneNode(const GltfReader& reader, const tinygltf::Node& node, std::size_t index) {
  SceneNode out;
  out.name = node.name;
  out.mesh = node.mesh;
  out.skin = node.skin;
  if (node.matrix.size() == 16) {
    out.hasMatrix = true;
    glm::dmat4 m;
    std::memcpy(glm::value_ptr(m), node.matrix.data(), sizeof(double) * 16);  // column-major, as glTF
    out.matrix = glm::mat4(m);
  }
  if (node.translation.size() == 3) out.translation = glm::vec3(node.translation[0], node.translation[1], node.translation[2]);
  if (node.scale.size() == 3) out.scale = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
  if (node.rotation.size() == 4) {
    // glTF stores x, y, z, w. Files round quaternions off unit length (SimpleSkin's keys by
    // 1.5e-4): normalize, or the rotation also scales.
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double length = glm::length(q);
    if (!(length > 1e-12) || !std::isfinite(length)) reader.fail(nodeLabel(index) + " has a zero or non-finite rotation");
    out.rotation = glm::quat(q / length);
  }
  return out;
}

void loadSkins(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset) {
  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& skin = model.skins[s];
    const std::string where = "skin " + std::to_string(s);
    AssetSkin out;
    out.name = skin.name;
    out.skeleton = skin.skeleton;
    if (skin.joints.empty()) reader.fail(where + " has no joints");
    if (skin.joints.size() > 65536) reader.fail(where + " has " + std::to_string(skin.joints.size()) + " joints, over 65536");
    for (const int j : skin.joints) {
      if (j < 0 || static_cast<std::size_t>(j) >= model.nodes.size()) {
        reader.fail(where + " names joint node " + std::to_string(j) + ", which does not exist");
      }
      out.joints.push_back(static_cast<std::uint32_t>(j));
    }
    out.inverseBindMatrices.assign(out.joints.size(), glm::mat4(1.0f));
    if (skin.inverseBindMatrices >= 0) {
      const std::string role = where + " inverseBindMatrices";
      const std::vector<float> f = reader.readFloats(skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4, role);
      if (f.size() != 16 * out.joints.size()) {
        reader.fail(GltfReader::label(skin.inverseBindMatrices, role) + " has " + std::to_string(f.size() / 16) +
                    " matrices for " + std::to_string(out.joints.size()) + " joints");
      }
      for (std::size_t j = 0; j < out.joints.size(); ++j) out.inverseBindMatrices[j] = glm::make_mat4(&f[16 * j]);
    }
    asset.skins.push_back(std::move(out));
  }
}

}  // namespace

SkinWeights loadSkinWeights(const GltfReader& reader, const std::map<std::string, int>& attributes,
                            const std::string& where, std::size_t vertices) {
  SkinWeights out;
  std::uint32_t sets = 0;
  while (attributes.count("JOINTS_" + std::to_string(sets)) || attributes.count("WEIGHTS_" + std::to_string(sets))) ++sets;
  if (sets == 0) return out;
  out.influences = 4 * sets;
  out.joints.assign(vertices * out.influences, 0);
  out.weights.assign(vertices * out.influences, 0.0f);
  for (std::uint32_t set = 0; set < sets; ++set) {
    const std::string joints = "JOINTS_" + std::to_string(set), weights = "WEIGHTS_" + std::to_string(set);
    if (!attributes.count(joints) || !attributes.count(weights)) {
      reader.fail(where + " has " + (attributes.count(joints) ? joints + " without " + weights : weights + " without " + joints));
    }
    const std::vector<float> j = reader.readFloats(attributes.at(joints), TINYGLTF_TYPE_VEC4, where + " " + joints);
    const std::vector<float> w = reader.readFloats(attributes.at(weights), TINYGLTF_TYPE_VEC4, where + " " + weights);
    if (j.size() != 4 * vertices || w.size() != 4 * vertices) {
      reader.fail(where + " " + joints + " / " + weights + " have " + std::to_string(j.size() / 4) + " / " +
                  std::to_string(w.size() / 4) + " elements for " + std::to_string(vertices) + " vertices");
    }
    for (std::size_t v = 0; v < vertices; ++v) {
      for (std::size_t k = 0; k < 4; ++k) {
        const float joint = j[4 * v + k], weight = w[4 * v + k];
        if (weight < 0.0f) reader.fail(where + " " + weights + " vertex " + std::to_string(v) + " has a negative weight");
        if (joint < 0.0f || joint > 65535.0f) reader.fail(where + " " + joints + " vertex " + std::to_string(v) + " names joint " + std::to_string(joint));
        out.joints[v * out.influences + 4 * set + k] = static_cast<std::uint16_t>(joint);
        out.weights[v * out.influences + 4 * set + k] = weight;
      }
    }
  }
  for (std::size_t v = 0; v < vertices; ++v) {  // the spec asks for sums of 1; files round
    float* w = &out.weights[v * out.influences];
    double sum = 0.0;
    for (std::uint32_t k = 0; k < out.influences; ++k) sum += w[k];
    for (std::uint32_t k = 0; k < out.influences; ++k) {
      if (sum > 0.0) w[k] = static_cast<float>(w[k] / sum);
      if (w[k] != 0.0f) out.maxJoint = std::max(out.maxJoint, out.joints[v * out.influences + k]);
    }
  }
  return out;
}

void loadScene(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset) {
  for (std::size_t n = 0; n < model.nodes.size(); ++n) asset.sceneNodes.push_back(sceneNode(reader, model.nodes[n], n));
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    for (const int c : model.nodes[n].children) {
      if (c < 0 || static_cast<std::size_t>(c) >= model.nodes.size()) {
        reader.fail(nodeLabel(n) + " has child " + std::to_string(c) + ", which does not exist");
      }
      SceneNode& child = asset.sceneNodes[static_cast<std::size_t>(c)];
      if (child.parent >= 0 || static_cast<std::size_t>(c) == n) {
        reader.fail(nodeLabel(static_cast<std::size_t>(c)) + " has two parents or is its own (the hierarchy must be a forest)");
      }
      child.parent = static_cast<int>(n);
      asset.sceneNodes[n].children.push_back(static_cast<std::uint32_t>(c));
    }
  }
  for (std::size_t n = 0; n < asset.sceneNodes.size(); ++n) {  // a cycle would never reach a root
    std::size_t steps = 0;
    for (int p = static_cast<int>(n); p >= 0; p = asset.sceneNodes[static_cast<std::size_t>(p)].parent) {
      if (++steps > asset.sceneNodes.size()) reader.fail("the node hierarchy has a cycle through " + nodeLabel(n));
    }
    const SceneNode& node = asset.sceneNodes[n];
    if (node.skin >= 0 && static_cast<std::size_t>(node.skin) >= model.skins.size()) {
      reader.fail(nodeLabel(n) + " refers to skin " + std::to_string(node.skin) + ", which does not exist");
    }
  }
  if (!model.scenes.empty()) {
    if (model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) >= model.scenes.size()) {
      reader.fail("scene " + std::to_string(model.defaultScene) + " is the one shown but does not exist (the file has " +
                  std::to_string(model.scenes.size()) + " scenes)");
    }
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    for (const int r : model.scenes[static_cast<std::size_t>(scene)].nodes) {
      if (r < 0 || static_cast<std::size_t>(r) >= model.nodes.size()) reader.fail("the scene names node " + std::to_string(r) + ", which does not exist");
      asset.sceneRoots.push_back(static_cast<std::uint32_t>(r));
    }
  } else {
    for (std::size_t n = 0; n < asset.sceneNodes.size(); ++n) {
      if (asset.sceneNodes[n].parent < 0) asset.sceneRoots.push_back(static_cast<std::uint32_t>(n));
    }
  }
  loadSkins(reader, model, asset);
}

Interpolation interpolationOf(const std::string& name, const GltfReader& reader, const std::string& where) {
  if (name == "STEP") return Interpolation::Step;
  if (name == "LINEAR" || name.empty()) return Interpolation::Linear;
  if (name == "CUBICSPLINE") return Interpolation::CubicSpline;
  reader.fail(where + " has unknown interpolation '" + name + "'");
}

std::vector<float> keyTimes(const GltfReader& reader, int accessor, const std::string& where) {
  std::vector<float> times = reader.readFloats(accessor, TINYGLTF_TYPE_SCALAR, where + " input");
  if (times.empty()) reader.fail(where + " has no keyframes");
  if (times[0] < 0.0f) {  // glTF-Validator: ACCESSOR_ANIMATION_INPUT_NEGATIVE
    reader.fail(GltfReader::label(accessor, where + " input") + ": keyframe time 0 is " + std::to_string(times[0]) +
                "; glTF times are never negative");
  }
  for (std::size_t k = 1; k < times.size(); ++k) {
    if (!(times[k] > times[k - 1])) {
      reader.fail(GltfReader::label(accessor, where + " input") + ": keyframe times must strictly increase (time " +
                  std::to_string(k) + ")");
    }
  }
  return times;
}

NodeTrack loadNodeTrack(const GltfReader& reader, const tinygltf::Model& model, const tinygltf::Animation& animation,
                        const tinygltf::AnimationChannel& channel, const std::string& where) {
  NodeTrack track;
  if (channel.target_node < 0 || static_cast<std::size_t>(channel.target_node) >= model.nodes.size()) {
    reader.fail(where + " targets node " + std::to_string(channel.target_node) + ", which does not exist");
  }
  if (channel.sampler < 0 || static_cast<std::size_t>(channel.sampler) >= animation.samplers.size()) {
    reader.fail(where + " uses sampler " + std::to_string(channel.sampler) + ", which does not exist");
  }
  const tinygltf::AnimationSampler& sampler = animation.samplers[static_cast<std::size_t>(channel.sampler)];
  track.node = static_cast<std::uint32_t>(channel.target_node);
  track.path = channel.target_path == "rotation" ? NodePath::Rotation
             : channel.target_path == "scale"    ? NodePath::Scale
                                                 : NodePath::Translation;
  track.interpolation = interpolationOf(sampler.interpolation, reader, where);
  const int type = track.path == NodePath::Rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
  track.times = keyTimes(reader, sampler.input, where);
  track.values = reader.readFloats(sampler.output, type, where + " output");
  const std::size_t perKey = (type == TINYGLTF_TYPE_VEC4 ? 4u : 3u) * (track.interpolation == Interpolation::CubicSpline ? 3u : 1u);
  if (track.values.size() != perKey * track.times.size()) {
    reader.fail(GltfReader::label(sampler.output, where + " output") + " has " + std::to_string(track.values.size()) +
                " values; " + std::to_string(track.times.size()) + " keyframes x " + std::to_string(perKey) + " expected");
  }
  return track;
}

}  // namespace sparsemorph::gltf
