#pragma once
// Internal to the glTF loader: the node hierarchy, skins, joint influences and node animation
// channels (gltf_scene.cpp), each read through GltfReader's bounds checks.
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "assets/gltf_raw.h"
#include "assets/gltf_reader.h"
#include "sparsemorph/assets/load_asset.h"

namespace sparsemorph::gltf {

// JOINTS_0.. / WEIGHTS_0.. of a primitive with `vertices` vertices, renormalized; empty when it
// has none. Throws naming the accessor for a JOINTS set without its WEIGHTS (or the other way),
// counts that differ from the vertices, negative weights.
SkinWeights loadSkinWeights(const GltfReader& reader, const std::map<std::string, int>& attributes,
                            const std::string& where, std::size_t vertices);

// asset.sceneNodes, asset.sceneRoots and asset.skins. Throws for a node, joint or mesh index
// past the arrays, a cycle, a node with two parents, inverse bind matrices that do not match the
// joints.
void loadScene(const GltfReader& reader, const tinygltf::Model& model, MorphAsset& asset);

// A sampler's interpolation; throws naming `where` for an unknown one.
Interpolation interpolationOf(const std::string& name, const GltfReader& reader, const std::string& where);
// A sampler's keyframe times: at least one, strictly increasing, or an error naming the accessor.
std::vector<float> keyTimes(const GltfReader& reader, int accessor, const std::string& where);

// A translation, rotation or scale channel of an animation as a NodeTrack. Throws naming the
// channel for a missing node or sampler, times that do not increase, a value count that does not
// match. `where` names the channel.
NodeTrack loadNodeTrack(const GltfReader& reader, const tinygltf::Model& model, const tinygltf::Animation& animation,
                        const tinygltf::AnimationChannel& channel, const std::string& where);

// asset.expressions from a VRM 1.0 or 0.x extension; binds that name a missing mesh, node or
// target are skipped with a warning in asset.warnings.
void loadVrmExpressions(const tinygltf::Model& model, const std::string& file, MorphAsset& asset);

// The extensions a file uses and requires: from the raw JSON, or from tinygltf's model where
// nothing needed the raw JSON parsed.
struct ExtensionNames {
  std::vector<std::string> used;
  std::vector<std::string> required;
};
ExtensionNames extensionNames(const RawGltf& raw);
ExtensionNames extensionNames(const tinygltf::Model& model);
// Throws Error naming the file and the extension when it requires one we do not decode (all but
// KHR_mesh_quantization, Draco and meshopt).
void checkExtensions(const ExtensionNames& extensions, const std::filesystem::path& path);
// When tinygltf refuses a file: a hint naming an extension it uses that we cannot read, or "".
std::string extensionHint(const ExtensionNames& extensions);
// A warning in asset.warnings for each extension the file uses (not requires) that is not read.
void warnIgnoredExtensions(const ExtensionNames& extensions, const std::filesystem::path& path, MorphAsset& asset);

// The file parsed by tinygltf from the bytes read once (`raw`), after the raw passes (required
// extensions, Draco checked, meshopt decoded), images left to the loader; `extensions` says what
// it uses. Throws Error naming the file when tinygltf refuses it, or an extension it requires
// that we do not decode (gltf_parse.cpp).
tinygltf::Model parseGltf(RawGltf& raw, bool binary, ExtensionNames& extensions);

// The accessor index of attribute `name` in a primitive's or target's map, or -1.
int attributeIndex(const std::map<std::string, int>& map, const char* name);
// An attribute accessor's count must equal the primitive's vertex count; throws naming it.
void checkCountOf(const GltfReader& reader, int index, const std::string& role, std::size_t vertices);
// One morph target of `mesh` (its base loaded), read straight into sparse deltas: a sparse
// accessor is never expanded to the vertex count. Without NORMAL deltas the normal delta is the
// change of the computed smooth normal under the target's positions (`derived` says so;
// `smoothBase` gives the base's smooth normals, computed once). gltf_targets.cpp.
MorphTarget loadMorphTarget(const GltfReader& reader, const std::map<std::string, int>& attributes,
                            const std::string& role, const std::string& name, const MorphMesh& mesh,
                            const std::function<const std::vector<glm::vec3>&()>& smoothBase, bool& derived);

// A KHR_animation_pointer channel that animates morph weights (/meshes/{m}/weights or
// /nodes/{n}/weights), read from the JSON: tinygltf 2.7 drops such channels (it requires a
// channel's node). Other pointers are skipped with a warning in asset.warnings.
struct PointerChannel {
  std::size_t animation = 0;
  std::size_t channel = 0;  // in the file's channel list
  int sampler = -1;
  bool mesh = false;        // /meshes/{index}/weights, else /nodes/{index}/weights
  std::uint32_t index = 0;
  std::string pointer;
};
std::vector<PointerChannel> weightPointers(const RawGltf& raw, MorphAsset& asset);

// A file as tinygltf should parse it: its JSON, and the GLB's BIN chunk (empty for .gltf).
struct PreparedGltf {
  std::string json;
  std::string bin;
};
// The file with every EXT_meshopt_compression buffer view decoded into a buffer of its own (a
// data URI) and the JSON pointed at it; nullopt when no view is compressed. Throws Error naming
// the file and the view for a range, count, stride, mode or filter out of bounds, or data that
// does not decode (gltf_meshopt.cpp).
std::optional<PreparedGltf> decodeMeshopt(RawGltf& raw);

// Every KHR_draco_mesh_compression primitive decoded and checked against what its accessors
// claim (attributes present, point and index counts, indices within the points), so that the
// decode tinygltf then does cannot read past what it assumes. Throws Error naming the file, the
// mesh and the primitive (gltf_draco.cpp).
void checkDraco(RawGltf& raw);


}  // namespace sparsemorph::gltf
