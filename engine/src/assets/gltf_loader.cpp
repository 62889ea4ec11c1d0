// glTF 2.0 (.gltf, .glb) -> MorphAsset. tinygltf parses the JSON and the buffers; every accessor is
// read here, with bounds checks, so that a bad file is an error naming the accessor, never a crash.
// Rules cited from the glTF 2.0 specification ("Accessors", "Morph Targets", "Animations") and
// KHR_mesh_quantization.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <tiny_gltf.h>

#include "sparsemorph/error.h"
#include "assets/gltf_reader.h"
#include "assets/gltf_scene.h"
#include "sparsemorph/assets/load_asset.h"
#include "util/open_failure.h"

namespace sparsemorph {
namespace {

using gltf::attributeIndex;
using gltf::checkCountOf;
using gltf::GltfReader;

// Groups the floats an accessor read into vectors of N. An element-wise copy, not memcpy: an
// accessor with count 0 reads as an empty vector whose data() may be null.
template <int N>
std::vector<glm::vec<N, float>> toVectors(const std::vector<float>& f, std::size_t count) {
  std::vector<glm::vec<N, float>> out(count);
  for (std::size_t v = 0; v < count && N * v + N <= f.size(); ++v) {
    for (int c = 0; c < N; ++c) out[v][c] = f[N * v + c];
  }
  return out;
}

// Target names: mesh.extras.targetNames (the Blender exporter's and three.js's convention), else
// the first primitive's extras.targetNames (the VRM exporters put them there), else target_<i>.
std::vector<std::string> targetNamesOf(const tinygltf::Mesh& mesh, std::size_t count) {
  std::vector<std::string> names(count);
  for (std::size_t t = 0; t < count; ++t) names[t] = "target_" + std::to_string(t);
  const tinygltf::Value* extras = &mesh.extras;
  if (!(extras->IsObject() && extras->Has("targetNames")) && !mesh.primitives.empty()) extras = &mesh.primitives[0].extras;
  if (extras->IsObject() && extras->Has("targetNames")) {
    const tinygltf::Value& list = extras->Get("targetNames");
    if (list.IsArray()) {
      for (std::size_t t = 0; t < std::min(count, list.ArrayLen()); ++t) {
        if (list.Get(static_cast<int>(t)).IsString()) names[t] = list.Get(static_cast<int>(t)).Get<std::string>();
      }
    }
  }
  return names;
}

// glTF-Validator's MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR: a target offsets an attribute of
// the base, so one the base lacks has nothing to move.
void checkTargetBases(const GltfReader& reader, const tinygltf::Primitive& prim, const std::string& where) {
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    for (const auto& [attribute, accessor] : prim.targets[t]) {
      if (!prim.attributes.count(attribute)) {
        reader.fail(where + " target " + std::to_string(t) + " has " + attribute + " but the primitive has no " + attribute +
                    " (a target attribute needs its base attribute)");
      }
    }
  }
}

// Triangle strips and fans as a triangle list (glTF 2.0 specification, "Meshes": strip triangle
// i is (v_i, v_i+1+i%2, v_i+2-i%2), fan triangle i is (v_i+1, v_i+2, v_0)).
std::vector<std::uint32_t> triangleList(const std::vector<std::uint32_t>& indices, std::size_t vertices, bool fan) {
  std::vector<std::uint32_t> v = indices;
  if (v.empty()) for (std::size_t i = 0; i < vertices; ++i) v.push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i + 2 < v.size(); ++i) {
    if (fan) out.insert(out.end(), {v[i + 1], v[i + 2], v[0]});
    else out.insert(out.end(), {v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]});
  }
  return out;
}

AssetPrimitive loadPrimitive(const GltfReader& reader, const tinygltf::Model& model, const std::string& file,
                             const tinygltf::Primitive& prim,
                             std::uint32_t m, std::uint32_t p, const std::vector<std::string>& targetNames) {
  const std::string where = "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
  const int positionIndex = attributeIndex(prim.attributes, "POSITION");
  if (positionIndex < 0) reader.fail(where + " has no POSITION attribute");

  AssetPrimitive out;
  out.mesh = m;
  out.primitive = p;
  if (prim.material >= 0 && static_cast<std::size_t>(prim.material) < model.materials.size()) {
    const auto& factor = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4) out.baseColor = glm::vec4(factor[0], factor[1], factor[2], factor[3]);
    const int texture = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorTexture.index;
    if (texture >= 0 && static_cast<std::size_t>(texture) < model.textures.size()) out.baseColorTexture = texture;
    out.doubleSided = model.materials[static_cast<std::size_t>(prim.material)].doubleSided;
  }
  MorphMesh& mesh = out.geometry;
  mesh.name = file + ": " + where;
  const auto positions = reader.readFloats(positionIndex, TINYGLTF_TYPE_VEC3, where + " POSITION");
  mesh.positions = toVectors<3>(positions, positions.size() / 3);
  const std::size_t vertices = mesh.positions.size();
  checkMeshCounts(mesh.name, vertices, prim.targets.size(), 0);
  const auto checkCount = [&](int index, const std::string& role) { checkCountOf(reader, index, role, vertices); };
  if (prim.indices >= 0) mesh.indices = reader.readIndices(prim.indices, where + " indices");
  if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP || prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    mesh.indices = triangleList(mesh.indices, vertices, prim.mode == TINYGLTF_MODE_TRIANGLE_FAN);
  }
  if (const int n = attributeIndex(prim.attributes, "NORMAL"); n >= 0) {
    checkCount(n, where + " NORMAL");
    mesh.normals = toVectors<3>(reader.readFloats(n, TINYGLTF_TYPE_VEC3, where + " NORMAL"), vertices);
  }
  if (const int t = attributeIndex(prim.attributes, "TANGENT"); t >= 0) {
    checkCount(t, where + " TANGENT");
    const auto f = reader.readFloats(t, TINYGLTF_TYPE_VEC4, where + " TANGENT");
    mesh.tangents = toVectors<4>(f, vertices);
  }
  if (const int uv = attributeIndex(prim.attributes, "TEXCOORD_0"); uv >= 0) {
    checkCount(uv, where + " TEXCOORD_0");
    const auto f = reader.readFloats(uv, TINYGLTF_TYPE_VEC2, where + " TEXCOORD_0");
    mesh.uvs = toVectors<2>(f, vertices);
  }
  for (std::uint32_t i : mesh.indices) {
    if (i >= vertices) {
      reader.fail(GltfReader::label(prim.indices, where + " indices") + " holds index " + std::to_string(i) +
                  " but the primitive has " + std::to_string(vertices) + " vertices");
    }
  }
  // Normals computed from positions, for a base without normals and for targets without NORMAL.
  std::vector<glm::vec3> computedBase;
  const std::function<const std::vector<glm::vec3>&()> smoothBase = [&]() -> const std::vector<glm::vec3>& {
    if (computedBase.empty()) computedBase = computeSmoothNormals(mesh.positions, mesh.indices);
    return computedBase;
  };
  if (mesh.normals.empty()) {
    mesh.normals = smoothBase();
    out.normalsComputed = true;
  }

  checkTargetBases(reader, prim, where);
  out.normalDeltasDerived.assign(prim.targets.size(), 0);
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    bool derived = false;
    const std::string name = t < targetNames.size() ? targetNames[t] : "target_" + std::to_string(t);
    mesh.targets.push_back(gltf::loadMorphTarget(reader, prim.targets[t], where + " target " + std::to_string(t), name, mesh,
                                      smoothBase, derived));
    out.normalDeltasDerived[t] = derived ? 1 : 0;
  }
  out.skin = gltf::loadSkinWeights(reader, prim.attributes, where, vertices);
  validate(mesh);
  return out;
}


// A weights channel of `node`'s mesh: its sampler's keys, checked against the mesh's targets.
WeightTrack loadWeightTrack(const GltfReader& reader, const tinygltf::Model& model, const MorphAsset& asset,
                            const tinygltf::Animation& anim, int samplerIndex, int node, const std::string& where) {
  if (node < 0 || static_cast<std::size_t>(node) >= model.nodes.size()) {
    reader.fail(where + " targets node " + std::to_string(node) + ", which does not exist");
  }
  const tinygltf::Node& gltfNode = model.nodes[static_cast<std::size_t>(node)];
  if (gltfNode.mesh < 0 || static_cast<std::size_t>(gltfNode.mesh) >= asset.meshes.size()) {
    reader.fail(where + " animates the weights of node " + std::to_string(node) + ", which has no mesh");
  }
  if (samplerIndex < 0 || static_cast<std::size_t>(samplerIndex) >= anim.samplers.size()) {
    reader.fail(where + " uses sampler " + std::to_string(samplerIndex) + ", which does not exist");
  }
  const tinygltf::AnimationSampler& sampler = anim.samplers[static_cast<std::size_t>(samplerIndex)];
  WeightTrack track;
  track.node = static_cast<std::uint32_t>(node);
  track.mesh = static_cast<std::uint32_t>(gltfNode.mesh);
  track.targetCount = static_cast<std::uint32_t>(asset.meshes[track.mesh].targetNames.size());
  track.interpolation = gltf::interpolationOf(sampler.interpolation, reader, where);
  track.times = gltf::keyTimes(reader, sampler.input, where);
  track.values = reader.readFloats(sampler.output, TINYGLTF_TYPE_SCALAR, where + " output");
  const std::uint64_t perKey = std::uint64_t(track.targetCount) * (track.interpolation == Interpolation::CubicSpline ? 3 : 1);
  if (track.values.size() != perKey * track.times.size()) {
    reader.fail(GltfReader::label(sampler.output, where + " output") + " has " + std::to_string(track.values.size()) +
                " values; " + std::to_string(track.times.size()) + " keyframes x " + std::to_string(perKey) +
                " expected for " + std::to_string(track.targetCount) + " targets");
  }
  return track;
}

void loadAnimations(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset,
                    const std::vector<gltf::PointerChannel>& pointers) {
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& anim = model.animations[a];
    WeightAnimation out;
    out.name = anim.name.empty() ? "animation_" + std::to_string(a) : anim.name;
    bool first = true;
    const auto extend = [&](float start, float end) {
      out.start = first ? start : std::min(out.start, start);
      out.end = first ? end : std::max(out.end, end);
      first = false;
    };
    for (std::size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = anim.channels[c];
      const std::string where = "animation " + std::to_string(a) + " '" + out.name + "' channel " + std::to_string(c);
      if (channel.target_path == "translation" || channel.target_path == "rotation" || channel.target_path == "scale") {
        NodeTrack track = gltf::loadNodeTrack(reader, model, anim, channel, where);
        extend(track.times.front(), track.times.back());
        out.nodeTracks.push_back(std::move(track));
        continue;
      }
      if (channel.target_path != "weights") continue;
      WeightTrack track = loadWeightTrack(reader, model, asset, anim, channel.sampler, channel.target_node, where);
      extend(track.times.front(), track.times.back());
      out.tracks.push_back(std::move(track));
    }
    for (const gltf::PointerChannel& p : pointers) {  // KHR_animation_pointer: morph weights
      if (p.animation != a) continue;
      const std::string where = "animation " + std::to_string(a) + " '" + out.name + "' channel " +
                                std::to_string(p.channel) + " (KHR_animation_pointer " + p.pointer + ")";
      for (const AssetNode& node : asset.nodes) {
        if (p.mesh ? node.mesh != p.index : node.node != p.index) continue;
        WeightTrack track = loadWeightTrack(reader, model, asset, anim, p.sampler, static_cast<int>(node.node), where);
        extend(track.times.front(), track.times.back());
        out.tracks.push_back(std::move(track));
      }
    }
    if (!out.tracks.empty() || !out.nodeTracks.empty()) asset.animations.push_back(std::move(out));
  }
}

// A skinned node's primitives name only joints its skin has.
void checkJoints(const GltfReader& reader, const MorphAsset& asset, const AssetNode& node) {
  if (node.skin < 0) return;
  const std::size_t joints = asset.skins[static_cast<std::size_t>(node.skin)].joints.size();
  for (const AssetPrimitive& p : asset.meshes[node.mesh].primitives) {
    if (!p.skin.empty() && p.skin.maxJoint >= joints) {
      reader.fail("mesh " + std::to_string(p.mesh) + " primitive " + std::to_string(p.primitive) + " names joint " +
                  std::to_string(p.skin.maxJoint) + " but node " + std::to_string(node.node) + "'s skin " +
                  std::to_string(node.skin) + " has " + std::to_string(joints) + " joints");
    }
  }
}

void loadNodes(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset) {
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                          ? model.defaultScene : 0;
    roots = model.scenes[static_cast<std::size_t>(scene)].nodes;
  } else {
    std::vector<std::uint8_t> isChild(model.nodes.size(), 0);
    for (const auto& n : model.nodes) {
      for (int c : n.children) if (c >= 0 && static_cast<std::size_t>(c) < isChild.size()) isChild[static_cast<std::size_t>(c)] = 1;
    }
    for (std::size_t i = 0; i < model.nodes.size(); ++i) if (!isChild[i]) roots.push_back(static_cast<int>(i));
  }
  std::function<void(int, const glm::mat4&, std::size_t)> visit = [&](int index, const glm::mat4& parent, std::size_t depth) {
    if (index < 0 || static_cast<std::size_t>(index) >= model.nodes.size()) {
      reader.fail("node " + std::to_string(index) + " is referenced but does not exist");
    }
    if (depth > model.nodes.size()) reader.fail("the node hierarchy has a cycle through node " + std::to_string(index));
    const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
    const glm::mat4 world = parent * localTransform(asset.sceneNodes[static_cast<std::size_t>(index)]);
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= asset.meshes.size()) {
        reader.fail("node " + std::to_string(index) + " refers to mesh " + std::to_string(node.mesh) + ", which does not exist");
      }
      AssetNode out;
      out.node = static_cast<std::uint32_t>(index);
      out.mesh = static_cast<std::uint32_t>(node.mesh);
      out.world = world;
      out.skin = node.skin;
      checkJoints(reader, asset, out);
      const AssetMesh& mesh = asset.meshes[out.mesh];
      if (!node.weights.empty()) {
        if (node.weights.size() != mesh.targetNames.size()) {
          reader.fail("node " + std::to_string(index) + " has " + std::to_string(node.weights.size()) +
                      " weights but mesh " + std::to_string(node.mesh) + " has " +
                      std::to_string(mesh.targetNames.size()) + " targets");
        }
        out.weights.assign(node.weights.begin(), node.weights.end());
      } else {
        out.weights = mesh.defaultWeights;
      }
      asset.nodes.push_back(std::move(out));
    }
    for (int child : node.children) visit(child, world, depth + 1);
  };
  for (int root : roots) visit(root, glm::mat4(1.0f), 0);
}

// Decodes the image of glTF texture `t` (a file next to the asset, or a bufferView) with
// OpenImageIO into sRGB RGBA8.
TextureImage loadTexture(const tinygltf::Model& model, const std::filesystem::path& path, std::size_t t, HostBudget& budget) {
  TextureImage out;
  const int source = model.textures[t].source;
  out.source = path.string() + ": texture " + std::to_string(t) + " (image " + std::to_string(source) + ")";
  if (source < 0 || static_cast<std::size_t>(source) >= model.images.size()) {
    out.error = out.source + " does not exist";
    return out;
  }
  const tinygltf::Image& image = model.images[static_cast<std::size_t>(source)];
  std::unique_ptr<OIIO::ImageInput> in;
  std::vector<unsigned char> bytes;
  std::unique_ptr<OIIO::Filesystem::IOMemReader> memory;
  if (image.bufferView >= 0 && static_cast<std::size_t>(image.bufferView) < model.bufferViews.size()) {
    const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(image.bufferView)];
    if (view.buffer >= 0 && static_cast<std::size_t>(view.buffer) < model.buffers.size() &&
        view.byteOffset + view.byteLength <= model.buffers[static_cast<std::size_t>(view.buffer)].data.size()) {
      const auto& data = model.buffers[static_cast<std::size_t>(view.buffer)].data;
      bytes.assign(data.begin() + static_cast<std::ptrdiff_t>(view.byteOffset),
                   data.begin() + static_cast<std::ptrdiff_t>(view.byteOffset + view.byteLength));
      memory = std::make_unique<OIIO::Filesystem::IOMemReader>(bytes.data(), bytes.size());
      const std::string hint = image.mimeType == "image/png" ? "embedded.png" : "embedded.jpg";
      in = OIIO::ImageInput::open(hint, nullptr, memory.get());
    }
  } else if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0) {
    in = OIIO::ImageInput::open((path.parent_path() / image.uri).string());
  } else {
    out.error = out.source + ": data-URI images are not supported yet";
    return out;
  }
  if (!in) {
    out.error = out.source + " cannot be read: " + OIIO::geterror();
    return out;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.width > 16384 || spec.height > 16384 || spec.nchannels <= 0) {
    out.error = out.source + " is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " with " +
                std::to_string(spec.nchannels) + " channels; at most 16384 x 16384 is read";
    return out;
  }
  // Only the channels used (at most 4): a many-channel file decodes no more than RGBA.
  const int channels = std::min(spec.nchannels, 4);
  const std::uint64_t texels = std::uint64_t(spec.width) * std::uint64_t(spec.height);
  budget.charge(texels * (4 + std::uint64_t(channels)), out.source + " (" + std::to_string(spec.width) + " x " +
                                                            std::to_string(spec.height) + ")");
  std::vector<std::uint8_t> pixels(texels * std::uint64_t(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, pixels.data())) {
    out.error = out.source + " cannot be decoded: " + in->geterror();
    return out;
  }
  out.width = static_cast<std::uint32_t>(spec.width);
  out.height = static_cast<std::uint32_t>(spec.height);
  out.rgba.resize(std::size_t(out.width) * out.height * 4);
  for (std::size_t p = 0; p < std::size_t(out.width) * out.height; ++p) {
    for (int c = 0; c < 4; ++c) {
      out.rgba[p * 4 + c] = c < channels ? pixels[p * channels + c] : (c == 3 ? 255 : pixels[p * channels]);
    }
  }
  return out;
}

}  // namespace

MorphAsset loadGltf(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  std::ifstream probe(path, std::ios::binary);
  if (!probe || util::isDirectory(path)) throw Error(util::openFailure(path));
  char magic[4] = {0, 0, 0, 0};
  probe.read(magic, 4);
  const bool binary = probe.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
  probe.close();

  HostBudget budget(file, options.hostBytes);
  gltf::RawGltf raw = gltf::readRawGltf(path, binary, &budget);
  gltf::ExtensionNames extensions;
  const tinygltf::Model model = gltf::parseGltf(raw, binary, extensions);
  const GltfReader reader(model, file, budget);
  MorphAsset asset;
  asset.source = file;
  gltf::warnIgnoredExtensions(extensions, path, asset);
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    const tinygltf::Mesh& gm = model.meshes[m];
    AssetMesh mesh;
    mesh.name = gm.name.empty() ? "mesh_" + std::to_string(m) : gm.name;
    const std::size_t targets = gm.primitives.empty() ? 0 : gm.primitives[0].targets.size();
    mesh.targetNames = targetNamesOf(gm, targets);
    if (!gm.weights.empty() && gm.weights.size() != targets) {
      reader.fail("mesh " + std::to_string(m) + " has " + std::to_string(gm.weights.size()) + " default weights but " +
                  std::to_string(targets) + " targets");
    }
    mesh.defaultWeights.assign(targets, 0.0f);
    for (std::size_t t = 0; t < gm.weights.size(); ++t) mesh.defaultWeights[t] = static_cast<float>(gm.weights[t]);
    for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
      if (gm.primitives[p].targets.size() != targets) {
        reader.fail("mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " has " +
                    std::to_string(gm.primitives[p].targets.size()) + " targets but primitive 0 has " +
                    std::to_string(targets) + " (all primitives of a mesh must have the same targets)");
      }
      const int mode = gm.primitives[p].mode;
      if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {  // points and lines: not drawn
        asset.warnings.push_back(file + ": mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " has mode " +
                                 std::to_string(mode) + " (points or lines): skipped, only triangles are drawn");
        continue;
      }
      if (mode > TINYGLTF_MODE_TRIANGLE_FAN) {
        reader.fail("mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " has unknown mode " + std::to_string(mode));
      }
      mesh.primitives.push_back(loadPrimitive(reader, model, file, gm.primitives[p], static_cast<std::uint32_t>(m),
                                              static_cast<std::uint32_t>(p), mesh.targetNames));
    }
    asset.meshes.push_back(std::move(mesh));
  }
  gltf::loadScene(reader, model, asset);
  loadNodes(reader, model, asset);
  loadAnimations(reader, model, asset, gltf::weightPointers(raw, asset));
  gltf::loadVrmExpressions(model, file, asset);
  for (std::size_t t = 0; t < model.textures.size(); ++t) asset.textures.push_back(loadTexture(model, path, t, budget));
  return asset;
}

}  // namespace sparsemorph
