// Which glTF extensions a file requires, read before tinygltf parses it: a file that needs one we
// do not decode gets an error naming the extension, not the parser's complaint about what the
// extension replaced (Draco: "accessor[0] invalid bufferView"; meshopt: "Invalid byteLength").
#include <algorithm>
#include <regex>

#include <nlohmann/json.hpp>

#include "assets/gltf_raw.h"
#include "assets/gltf_scene.h"
#include "sparsemorph/error.h"

namespace sparsemorph::gltf {
namespace {

const char* whatItIs(const std::string& name) {
  if (name == "KHR_draco_mesh_compression") return "Draco-compressed geometry";
  if (name == "EXT_meshopt_compression") return "meshoptimizer-compressed buffer views";
  if (name == "KHR_animation_pointer") return "animation channels that target JSON pointers";
  return "an extension";
}

std::vector<std::string> names(const nlohmann::json& json, const char* key) {
  std::vector<std::string> out;
  if (!json.is_object() || !json.contains(key) || !json[key].is_array()) return out;
  for (const auto& e : json[key]) if (e.is_string()) out.push_back(e.get<std::string>());
  return out;
}

// The extensions whose data the loader reads; any other is ignored.
bool read(const std::string& name) {
  static const char* const known[] = {"KHR_mesh_quantization", "KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                      "KHR_animation_pointer", "VRMC_vrm", "VRM"};
  for (const char* k : known) if (name == k) return true;
  return false;
}

}  // namespace

ExtensionNames extensionNames(const RawGltf& raw) {
  return {names(raw.json, "extensionsUsed"), names(raw.json, "extensionsRequired")};
}

ExtensionNames extensionNames(const tinygltf::Model& model) { return {model.extensionsUsed, model.extensionsRequired}; }

void checkExtensions(const ExtensionNames& extensions, const std::filesystem::path& path) {
  for (const std::string& name : extensions.required) {
    if (name == "KHR_mesh_quantization") continue;       // read by our accessor code
    if (name == "KHR_draco_mesh_compression") continue;  // decoded by tinygltf with libdraco (tinygltf_build.cpp)
    if (name == "EXT_meshopt_compression") continue;     // decoded before parsing (gltf_meshopt.cpp)
    throw Error(path.string() + ": requires the glTF extension " + name + " (" + whatItIs(name) +
                "), which sparsemorph does not decode yet");
  }
}

std::string extensionHint(const ExtensionNames& extensions) {
  std::string ignored;
  for (const std::string& name : extensions.used) {
    if (!read(name)) ignored += (ignored.empty() ? "" : ", ") + name;
  }
  return ignored.empty() ? "" : " (the file also uses " + ignored + ", which sparsemorph ignores)";
}

void warnIgnoredExtensions(const ExtensionNames& extensions, const std::filesystem::path& path, MorphAsset& asset) {
  const std::vector<std::string>& required = extensions.required;
  for (const std::string& name : extensions.used) {
    if (read(name) || std::find(required.begin(), required.end(), name) != required.end()) continue;
    asset.warnings.push_back(path.string() + ": uses the glTF extension " + name +
                             ", which sparsemorph ignores (not required: the asset is read without it)");
  }
}

std::vector<PointerChannel> weightPointers(const RawGltf& raw, MorphAsset& asset) {
  std::vector<PointerChannel> out;
  const nlohmann::json& json = raw.json;
  const std::filesystem::path& path = raw.path;
  if (!json.is_object() || !json.contains("animations") || !json["animations"].is_array()) return out;
  static const std::regex weights("^/(meshes|nodes)/([0-9]{1,9})/weights$");
  const nlohmann::json& animations = json["animations"];
  for (std::size_t a = 0; a < animations.size(); ++a) {
    const nlohmann::json& channels = animations[a].value("channels", nlohmann::json::array());
    for (std::size_t c = 0; c < channels.size() && channels.is_array(); ++c) {
      const nlohmann::json& target = channels[c].value("target", nlohmann::json::object());
      if (!target.is_object() || target.value("path", "") != "pointer") continue;
      const auto pointer = target.value("extensions", nlohmann::json::object())
                               .value("KHR_animation_pointer", nlohmann::json::object()).value("pointer", "");
      std::smatch m;
      const std::string where = path.string() + ": animation " + std::to_string(a) + " channel " + std::to_string(c) +
                                " (KHR_animation_pointer '" + pointer + "')";
      if (!std::regex_match(pointer, m, weights)) {
        asset.warnings.push_back(where + ": skipped, only morph weights are animated through pointers");
        continue;
      }
      PointerChannel p{a, c, channels[c].value("sampler", -1), m[1] == "meshes", static_cast<std::uint32_t>(std::stoul(m[2])), pointer};
      const std::size_t limit = p.mesh ? asset.meshes.size() : asset.sceneNodes.size();
      if (p.index >= limit) {
        asset.warnings.push_back(where + ": skipped, it names " + (p.mesh ? "mesh " : "node ") + std::to_string(p.index) +
                                 ", which does not exist");
        continue;
      }
      out.push_back(std::move(p));
    }
  }
  return out;
}

}  // namespace sparsemorph::gltf
