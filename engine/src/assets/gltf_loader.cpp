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
#include "sparsemorph/assets/morph_asset.h"

namespace sparsemorph {
namespace {

constexpr std::uint64_t kMaxAccessorElements = MeshLimits::maxVertices * 4ull;

bool ignoreImages(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                  void*) {
  return true;  // geometry only; the renderer (issue 4) loads textures itself
}

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "a matrix or unknown type";
  }
}

int componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as float. Normalized integers map to [-1, 1] or [0, 1] (spec "Animations",
// KHR_mesh_quantization: signed c / (2^(b-1) - 1) clamped at -1, unsigned c / (2^b - 1)).
float readComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(v / 127.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0f : static_cast<float>(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0f : static_cast<float>(v);
    }
    default: return 0.0f;
  }
}

std::uint32_t readIndex(const unsigned char* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string file) : model_(model), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  // count x components floats of a float or (normalized) integer accessor of the given type.
  std::vector<float> readFloats(int index, int type, const std::string& role) const {
    const tinygltf::Accessor& a = accessor(index, role);
    const std::string where = label(index, role);
    if (a.type != type) {
      fail(where + " has type " + typeName(a.type) + ", expected " + typeName(type));
    }
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || componentSize(a.componentType) == 0) {
      fail(where + " has unsupported component type " + std::to_string(a.componentType) +
           " (float, or normalized / unnormalized byte or short)");
    }
    const int comps = componentCount(type);
    std::vector<float> out(a.count * comps, 0.0f);
    forEachElement(a, where, [&](std::size_t i, const unsigned char* p) {
      for (int c = 0; c < comps; ++c) {
        out[i * comps + c] = readComponent(p + c * componentSize(a.componentType), a.componentType, a.normalized);
      }
    });
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i])) {
        std::ostringstream s;
        s << where << ": element " << i / comps << " component " << i % comps << " is " << out[i];
        fail(s.str());
      }
    }
    return out;
  }

  std::vector<std::uint32_t> readIndices(int index, const std::string& role) const {
    const tinygltf::Accessor& a = accessor(index, role);
    const std::string where = label(index, role);
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(where + " has type " + typeName(a.type) + ", expected SCALAR");
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      fail(where + " has component type " + std::to_string(a.componentType) +
           "; indices must be unsigned byte, short or int");
    }
    std::vector<std::uint32_t> out(a.count, 0);
    forEachElement(a, where, [&](std::size_t i, const unsigned char* p) { out[i] = readIndex(p, a.componentType); });
    return out;
  }

  std::size_t count(int index, const std::string& role) const { return accessor(index, role).count; }

  static std::string label(int index, const std::string& role) {
    return "accessor " + std::to_string(index) + " (" + role + ")";
  }

 private:
  const tinygltf::Accessor& accessor(int index, const std::string& role) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
      fail(label(index, role) + " does not exist (the file has " + std::to_string(model_.accessors.size()) +
           " accessors)");
    }
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
    if (a.count > kMaxAccessorElements) {
      fail(label(index, role) + " claims " + std::to_string(a.count) + " elements, more than the limit of " +
           std::to_string(kMaxAccessorElements));
    }
    return a;
  }

  // The bytes [offset, offset + size) of a buffer view, checked against the view and its buffer.
  const unsigned char* viewBytes(int viewIndex, std::uint64_t offset, std::uint64_t size,
                                 const std::string& where) const {
    if (viewIndex < 0 || static_cast<std::size_t>(viewIndex) >= model_.bufferViews.size()) {
      fail(where + " refers to bufferView " + std::to_string(viewIndex) + ", which does not exist");
    }
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(viewIndex)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
      fail(where + ": bufferView " + std::to_string(viewIndex) + " refers to buffer " + std::to_string(view.buffer) +
           ", which does not exist");
    }
    const std::vector<unsigned char>& data = model_.buffers[static_cast<std::size_t>(view.buffer)].data;
    if (std::uint64_t(view.byteOffset) + view.byteLength > data.size()) {
      fail(where + ": bufferView " + std::to_string(viewIndex) + " (bytes " + std::to_string(view.byteOffset) + " to " +
           std::to_string(view.byteOffset + view.byteLength) + ") lies outside buffer " + std::to_string(view.buffer) +
           " of " + std::to_string(data.size()) + " bytes");
    }
    if (offset + size > view.byteLength) {
      fail(where + " reads bytes " + std::to_string(offset) + " to " + std::to_string(offset + size) +
           " of bufferView " + std::to_string(viewIndex) + ", which has " + std::to_string(view.byteLength));
    }
    return data.data() + view.byteOffset + offset;
  }

  template <typename Fn>
  void forEachElement(const tinygltf::Accessor& a, const std::string& where, Fn&& fn) const {
    const std::uint64_t elementSize = std::uint64_t(componentSize(a.componentType)) * componentCount(a.type);
    if (elementSize == 0) fail(where + " has an unknown type or component type");
    if (a.bufferView >= 0 && a.count > 0) {  // without a bufferView the dense part is zeros
      const std::size_t view = static_cast<std::size_t>(a.bufferView);
      const std::uint64_t declared = view < model_.bufferViews.size() ? model_.bufferViews[view].byteStride : 0;
      if (declared != 0 && declared < elementSize) {
        fail(where + ": byteStride " + std::to_string(declared) + " is smaller than an element (" +
             std::to_string(elementSize) + " bytes)");
      }
      const std::uint64_t stride = declared ? declared : elementSize;
      const unsigned char* base =
          viewBytes(a.bufferView, a.byteOffset, (a.count - 1) * stride + elementSize, where);
      for (std::size_t i = 0; i < a.count; ++i) fn(i, base + i * stride);
    }
    if (a.sparse.isSparse) {
      const auto n = static_cast<std::uint64_t>(std::max(a.sparse.count, 0));
      if (a.sparse.count <= 0 || n > a.count) {
        fail(where + ": sparse count " + std::to_string(a.sparse.count) + " must be in 1.." + std::to_string(a.count));
      }
      const int indexType = a.sparse.indices.componentType;
      if (indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        fail(where + ": sparse indices have component type " + std::to_string(indexType));
      }
      const std::uint64_t indexSize = static_cast<std::uint64_t>(componentSize(indexType));
      const unsigned char* indices = viewBytes(a.sparse.indices.bufferView,
                                               static_cast<std::uint64_t>(std::max(a.sparse.indices.byteOffset, 0)),
                                               n * indexSize, where + " sparse indices");
      const unsigned char* values = viewBytes(a.sparse.values.bufferView,
                                              static_cast<std::uint64_t>(std::max(a.sparse.values.byteOffset, 0)),
                                              n * elementSize, where + " sparse values");
      std::int64_t previous = -1;
      for (std::uint64_t k = 0; k < n; ++k) {
        const std::uint32_t target = readIndex(indices + k * indexSize, indexType);
        if (target >= a.count) {
          fail(where + ": sparse index " + std::to_string(k) + " is " + std::to_string(target) + ", past the " +
               std::to_string(a.count) + " elements of the accessor");
        }
        if (std::int64_t(target) <= previous) {
          fail(where + ": sparse indices must strictly increase (index " + std::to_string(k) + " is " +
               std::to_string(target) + ")");
        }
        previous = target;
        fn(target, values + k * elementSize);
      }
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
};

std::vector<glm::vec3> toVec3(const std::vector<float>& f) {
  std::vector<glm::vec3> out(f.size() / 3);
  std::memcpy(out.data(), f.data(), out.size() * sizeof(glm::vec3));
  return out;
}

glm::mat4 localMatrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    glm::dmat4 m;
    std::memcpy(glm::value_ptr(m), node.matrix.data(), sizeof(double) * 16);  // column-major, as glTF
    return glm::mat4(m);
  }
  glm::dmat4 m(1.0);
  if (node.translation.size() == 3) m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);  // glTF: x, y, z, w
    m *= glm::mat4_cast(q);
  }
  if (node.scale.size() == 3) m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  return glm::mat4(m);
}

std::vector<std::string> targetNamesOf(const tinygltf::Mesh& mesh, std::size_t count) {
  std::vector<std::string> names(count);
  for (std::size_t t = 0; t < count; ++t) names[t] = "target_" + std::to_string(t);
  if (mesh.extras.IsObject() && mesh.extras.Has("targetNames")) {
    const tinygltf::Value& list = mesh.extras.Get("targetNames");
    if (list.IsArray()) {
      for (std::size_t t = 0; t < std::min(count, list.ArrayLen()); ++t) {
        if (list.Get(static_cast<int>(t)).IsString()) names[t] = list.Get(static_cast<int>(t)).Get<std::string>();
      }
    }
  }
  return names;
}

AssetPrimitive loadPrimitive(const GltfReader& reader, const tinygltf::Model& model, const std::string& file,
                             const tinygltf::Primitive& prim,
                             std::uint32_t m, std::uint32_t p, const std::vector<std::string>& targetNames) {
  const std::string where = "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
  if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
    reader.fail(where + " has mode " + std::to_string(prim.mode) + "; only triangles (mode 4) are supported");
  }
  const auto attribute = [&](const std::map<std::string, int>& map, const char* name) {
    const auto it = map.find(name);
    return it == map.end() ? -1 : it->second;
  };
  const int positionIndex = attribute(prim.attributes, "POSITION");
  if (positionIndex < 0) reader.fail(where + " has no POSITION attribute");

  AssetPrimitive out;
  out.mesh = m;
  out.primitive = p;
  if (prim.material >= 0 && static_cast<std::size_t>(prim.material) < model.materials.size()) {
    const auto& factor = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4) out.baseColor = glm::vec4(factor[0], factor[1], factor[2], factor[3]);
    const int texture = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorTexture.index;
    if (texture >= 0 && static_cast<std::size_t>(texture) < model.textures.size()) out.baseColorTexture = texture;
  }
  MorphMesh& mesh = out.geometry;
  mesh.name = file + ": " + where;
  mesh.positions = toVec3(reader.readFloats(positionIndex, TINYGLTF_TYPE_VEC3, where + " POSITION"));
  const std::size_t vertices = mesh.positions.size();
  checkMeshCounts(mesh.name, vertices, prim.targets.size(), 0);
  auto checkCount = [&](int index, const std::string& role) {
    const std::size_t n = reader.count(index, role);
    if (n != vertices) {
      reader.fail(GltfReader::label(index, role) + " has " + std::to_string(n) + " elements but the primitive has " +
                  std::to_string(vertices) + " vertices");
    }
  };
  if (prim.indices >= 0) mesh.indices = reader.readIndices(prim.indices, where + " indices");
  if (const int n = attribute(prim.attributes, "NORMAL"); n >= 0) {
    checkCount(n, where + " NORMAL");
    mesh.normals = toVec3(reader.readFloats(n, TINYGLTF_TYPE_VEC3, where + " NORMAL"));
  }
  if (const int t = attribute(prim.attributes, "TANGENT"); t >= 0) {
    checkCount(t, where + " TANGENT");
    const auto f = reader.readFloats(t, TINYGLTF_TYPE_VEC4, where + " TANGENT");
    mesh.tangents.resize(vertices);
    std::memcpy(mesh.tangents.data(), f.data(), f.size() * sizeof(float));
  }
  if (const int uv = attribute(prim.attributes, "TEXCOORD_0"); uv >= 0) {
    checkCount(uv, where + " TEXCOORD_0");
    const auto f = reader.readFloats(uv, TINYGLTF_TYPE_VEC2, where + " TEXCOORD_0");
    mesh.uvs.resize(vertices);
    std::memcpy(mesh.uvs.data(), f.data(), f.size() * sizeof(float));
  }
  for (std::uint32_t i : mesh.indices) {
    if (i >= vertices) {
      reader.fail(GltfReader::label(prim.indices, where + " indices") + " holds index " + std::to_string(i) +
                  " but the primitive has " + std::to_string(vertices) + " vertices");
    }
  }
  // Normals computed from positions, for a base without normals and for targets without NORMAL.
  std::vector<glm::vec3> computedBase;
  auto smoothBase = [&]() -> const std::vector<glm::vec3>& {
    if (computedBase.empty()) computedBase = computeSmoothNormals(mesh.positions, mesh.indices);
    return computedBase;
  };
  if (mesh.normals.empty()) {
    mesh.normals = smoothBase();
    out.normalsComputed = true;
  }

  out.normalDeltasDerived.assign(prim.targets.size(), 0);
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    const std::string role = where + " target " + std::to_string(t);
    const int pi = attribute(prim.targets[t], "POSITION");
    const int ni = attribute(prim.targets[t], "NORMAL");
    std::vector<glm::vec3> dp(vertices, glm::vec3(0.0f));
    std::vector<glm::vec3> dn;
    if (pi >= 0) {
      checkCount(pi, role + " POSITION");
      dp = toVec3(reader.readFloats(pi, TINYGLTF_TYPE_VEC3, role + " POSITION"));
    }
    if (ni >= 0) {
      checkCount(ni, role + " NORMAL");
      dn = toVec3(reader.readFloats(ni, TINYGLTF_TYPE_VEC3, role + " NORMAL"));
    } else if (pi >= 0) {
      // No NORMAL deltas: the change of the computed smooth normal under the target's positions.
      std::vector<glm::vec3> morphed(vertices);
      for (std::size_t v = 0; v < vertices; ++v) morphed[v] = mesh.positions[v] + dp[v];
      const std::vector<glm::vec3> after = computeSmoothNormals(morphed, mesh.indices);
      const std::vector<glm::vec3>& before = smoothBase();
      dn.resize(vertices);
      for (std::size_t v = 0; v < vertices; ++v) dn[v] = after[v] - before[v];
      out.normalDeltasDerived[t] = 1;
    }
    // Tangent deltas are VEC3 (spec, "Morph Targets"); they apply when the base has tangents.
    std::vector<glm::vec3> dt;
    if (const int ti = attribute(prim.targets[t], "TANGENT"); ti >= 0) {
      checkCount(ti, role + " TANGENT");
      const auto f = reader.readFloats(ti, TINYGLTF_TYPE_VEC3, role + " TANGENT");
      if (!mesh.tangents.empty()) dt = toVec3(f);
    }
    SparseBuildOptions options;
    options.source = mesh.name;
    mesh.targets.push_back(sparseTargetFromDeltas(t < targetNames.size() ? targetNames[t] : "target_" + std::to_string(t),
                                                  static_cast<std::uint32_t>(vertices), dp, dn, options, dt));
  }
  validate(mesh);
  return out;
}

Interpolation interpolationOf(const std::string& name, const GltfReader& reader, const std::string& where) {
  if (name == "STEP") return Interpolation::Step;
  if (name == "LINEAR" || name.empty()) return Interpolation::Linear;
  if (name == "CUBICSPLINE") return Interpolation::CubicSpline;
  reader.fail(where + " has unknown interpolation '" + name + "'");
}

void loadAnimations(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset) {
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& anim = model.animations[a];
    WeightAnimation out;
    out.name = anim.name.empty() ? "animation_" + std::to_string(a) : anim.name;
    bool first = true;
    for (std::size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = anim.channels[c];
      if (channel.target_path != "weights") continue;
      const std::string where = "animation " + std::to_string(a) + " '" + out.name + "' channel " + std::to_string(c);
      if (channel.target_node < 0 || static_cast<std::size_t>(channel.target_node) >= model.nodes.size()) {
        reader.fail(where + " targets node " + std::to_string(channel.target_node) + ", which does not exist");
      }
      const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(channel.target_node)];
      if (node.mesh < 0 || static_cast<std::size_t>(node.mesh) >= asset.meshes.size()) {
        reader.fail(where + " animates the weights of node " + std::to_string(channel.target_node) + ", which has no mesh");
      }
      if (channel.sampler < 0 || static_cast<std::size_t>(channel.sampler) >= anim.samplers.size()) {
        reader.fail(where + " uses sampler " + std::to_string(channel.sampler) + ", which does not exist");
      }
      const tinygltf::AnimationSampler& sampler = anim.samplers[static_cast<std::size_t>(channel.sampler)];
      WeightTrack track;
      track.node = static_cast<std::uint32_t>(channel.target_node);
      track.mesh = static_cast<std::uint32_t>(node.mesh);
      track.targetCount = static_cast<std::uint32_t>(asset.meshes[track.mesh].targetNames.size());
      track.interpolation = interpolationOf(sampler.interpolation, reader, where);
      track.times = reader.readFloats(sampler.input, TINYGLTF_TYPE_SCALAR, where + " input");
      track.values = reader.readFloats(sampler.output, TINYGLTF_TYPE_SCALAR, where + " output");
      if (track.times.empty()) reader.fail(where + " has no keyframes");
      for (std::size_t k = 1; k < track.times.size(); ++k) {
        if (!(track.times[k] > track.times[k - 1])) {
          reader.fail(GltfReader::label(sampler.input, where + " input") + ": keyframe times must strictly increase (time " +
                      std::to_string(k) + ")");
        }
      }
      const std::uint64_t perKey = std::uint64_t(track.targetCount) * (track.interpolation == Interpolation::CubicSpline ? 3 : 1);
      if (track.values.size() != perKey * track.times.size()) {
        reader.fail(GltfReader::label(sampler.output, where + " output") + " has " + std::to_string(track.values.size()) +
                    " values; " + std::to_string(track.times.size()) + " keyframes x " + std::to_string(perKey) +
                    " expected for " + std::to_string(track.targetCount) + " targets");
      }
      out.start = first ? track.times.front() : std::min(out.start, track.times.front());
      out.end = first ? track.times.back() : std::max(out.end, track.times.back());
      first = false;
      out.tracks.push_back(std::move(track));
    }
    if (!out.tracks.empty()) asset.animations.push_back(std::move(out));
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
    const glm::mat4 world = parent * localMatrix(node);
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= asset.meshes.size()) {
        reader.fail("node " + std::to_string(index) + " refers to mesh " + std::to_string(node.mesh) + ", which does not exist");
      }
      AssetNode out;
      out.node = static_cast<std::uint32_t>(index);
      out.mesh = static_cast<std::uint32_t>(node.mesh);
      out.world = world;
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
TextureImage loadTexture(const tinygltf::Model& model, const std::filesystem::path& path, std::size_t t) {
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
    out.error = out.source + " has an unusable size";
    return out;
  }
  std::vector<std::uint8_t> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data())) {
    out.error = out.source + " cannot be decoded: " + in->geterror();
    return out;
  }
  out.width = static_cast<std::uint32_t>(spec.width);
  out.height = static_cast<std::uint32_t>(spec.height);
  out.rgba.resize(std::size_t(out.width) * out.height * 4);
  for (std::size_t p = 0; p < std::size_t(out.width) * out.height; ++p) {
    for (int c = 0; c < 4; ++c) {
      out.rgba[p * 4 + c] = c < spec.nchannels ? pixels[p * spec.nchannels + c] : (c == 3 ? 255 : pixels[p * spec.nchannels]);
    }
  }
  return out;
}

}  // namespace

std::size_t MorphAsset::primitiveCount() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.primitives.size();
  return n;
}

MorphAsset loadGltf(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw Error(file + ": cannot open the file");
  char magic[4] = {0, 0, 0, 0};
  probe.read(magic, 4);
  const bool binary = probe.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
  probe.close();

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignoreImages, nullptr);
  std::string err;
  std::string warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, file);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    throw Error(file + ": not a valid glTF file: " + (err.empty() ? std::string("parse error") : err));
  }

  const GltfReader reader(model, file);
  MorphAsset asset;
  asset.source = file;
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
      mesh.primitives.push_back(loadPrimitive(reader, model, file, gm.primitives[p], static_cast<std::uint32_t>(m),
                                              static_cast<std::uint32_t>(p), mesh.targetNames));
    }
    asset.meshes.push_back(std::move(mesh));
  }
  loadNodes(reader, model, asset);
  loadAnimations(reader, model, asset);
  for (std::size_t t = 0; t < model.textures.size(); ++t) asset.textures.push_back(loadTexture(model, path, t));
  return asset;
}

}  // namespace sparsemorph
