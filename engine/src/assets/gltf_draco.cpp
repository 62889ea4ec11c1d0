// KHR_draco_mesh_compression (github.com/KhronosGroup/glTF, extensions/2.0/Khronos/
// KHR_draco_mesh_compression): a primitive's attributes and indices in one Draco stream. tinygltf
// decodes it (tinygltf_build.cpp) but trusts the stream: an attribute id the stream lacks is a
// null dereference there, counts that differ from the accessors go unchecked. So every stream is
// decoded here first, with Debian's libdraco, and checked against what the accessors claim.
#include <draco/compression/decode.h>

#include "assets/gltf_raw.h"
#include "assets/gltf_scene.h"

namespace sparsemorph::gltf {
namespace {

using json = nlohmann::json;

int componentsOf(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  return 0;
}

const json& accessor(RawGltf& raw, const json& index, const std::string& where) {
  const json& accessors = raw.json["accessors"];
  if (!index.is_number_unsigned() || !accessors.is_array() || index.get<std::size_t>() >= accessors.size()) {
    raw.fail(where + " refers to an accessor that does not exist");
  }
  return accessors[index.get<std::size_t>()];
}

std::unique_ptr<draco::Mesh> decodeStream(RawGltf& raw, const json& ext, const std::string& where) {
  const json& views = raw.json["bufferViews"];
  const json view = ext.value("bufferView", json());
  if (!view.is_number_unsigned() || !views.is_array() || view.get<std::size_t>() >= views.size()) {
    raw.fail(where + " refers to a bufferView that does not exist");
  }
  const json& v = views[view.get<std::size_t>()];
  const std::string& bytes = raw.buffer(v.value("buffer", 0ull));
  const std::uint64_t offset = v.value("byteOffset", 0ull), length = v.value("byteLength", 0ull);
  if (offset > bytes.size() || length > bytes.size() - offset) raw.fail(where + ": its bufferView reads past its buffer");
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data() + offset, length);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) raw.fail(where + ": the Draco stream does not decode (" + decoded.status().error_msg_string() + ")");
  return std::move(decoded).value();
}

void checkPrimitive(RawGltf& raw, const json& primitive, const std::string& where) {
  const json& ext = primitive["extensions"]["KHR_draco_mesh_compression"];
  const std::unique_ptr<draco::Mesh> mesh = decodeStream(raw, ext, where);
  const std::uint64_t points = mesh->num_points();
  // tinygltf sizes its decoded buffers from these, before any check of its own.
  if (points > MeshLimits::maxVertices || mesh->num_faces() > 3ull * MeshLimits::maxVertices) {
    raw.fail(where + ": the Draco stream decodes " + std::to_string(points) + " points and " +
             std::to_string(mesh->num_faces()) + " triangles; at most " + std::to_string(MeshLimits::maxVertices) + " points");
  }
  const json attributes = ext.value("attributes", json::object());
  for (auto it = attributes.begin(); attributes.is_object() && it != attributes.end(); ++it) {
    const std::string name = where + " " + it.key();
    if (!it.value().is_number_unsigned()) raw.fail(name + " has no Draco attribute id");
    const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(it.value().get<std::uint32_t>());
    if (!a) raw.fail(name + ": the Draco stream has no attribute " + std::to_string(it.value().get<std::uint32_t>()));
    if (!primitive.value("attributes", json::object()).contains(it.key())) raw.fail(name + " is not an attribute of the primitive");
    const json& acc = accessor(raw, primitive["attributes"][it.key()], name);
    const int component = acc.value("componentType", 0);
    if (component < 5120 || component > 5126 || component == 5124) {
      raw.fail(name + ": componentType " + std::to_string(component) + " is not a glTF attribute type");
    }
    if (acc.value("count", 0ull) != points || componentsOf(acc.value("type", "")) != a->num_components()) {
      raw.fail(name + ": the stream decodes " + std::to_string(points) + " points of " + std::to_string(a->num_components()) +
               " components, the accessor claims " + std::to_string(acc.value("count", 0ull)) + " " + acc.value("type", ""));
    }
  }
  if (!primitive.contains("indices")) return;
  const json& acc = accessor(raw, primitive["indices"], where + " indices");
  const int type = acc.value("componentType", 0);
  if (type != 5121 && type != 5123 && type != 5125) {
    raw.fail(where + " indices: componentType " + std::to_string(type) + " is not an index type");
  }
  const std::uint64_t limit = type == 5121 ? 256 : type == 5123 ? 65536 : 1ull << 32;
  if (acc.value("count", 0ull) != 3ull * mesh->num_faces() || points > limit) {
    raw.fail(where + " indices: the stream decodes " + std::to_string(mesh->num_faces()) + " triangles of " +
             std::to_string(points) + " points, the accessor claims " + std::to_string(acc.value("count", 0ull)) + " indices");
  }
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh->face(f)[k].value() >= points) raw.fail(where + " indices: the stream holds an index past its points");
    }
  }
}

}  // namespace

void checkDraco(RawGltf& raw) {
  if (!raw.json.is_object() || !raw.json.contains("meshes") || !raw.json["meshes"].is_array()) return;
  const json& meshes = raw.json["meshes"];
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const json primitives = meshes[m].value("primitives", json::array());
    for (std::size_t p = 0; primitives.is_array() && p < primitives.size(); ++p) {
      const json& prim = primitives[p];
      if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].contains("KHR_draco_mesh_compression")) continue;
      checkPrimitive(raw, prim, "mesh " + std::to_string(m) + " primitive " + std::to_string(p) + " (KHR_draco_mesh_compression)");
    }
  }
}

}  // namespace sparsemorph::gltf
