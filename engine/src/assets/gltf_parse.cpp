// A glTF file parsed by tinygltf from the bytes the loader read once (gltf_scene.h, parseGltf):
// the raw passes first where the file needs them (required extensions, Draco streams checked,
// meshopt views decoded), then tinygltf, whose external buffer reads go through the same cache.
#include <optional>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "assets/gltf_scene.h"
#include "sparsemorph/error.h"

namespace sparsemorph::gltf {
namespace {

bool ignoreImages(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                  void*) {
  return true;  // geometry only; the loader decodes textures itself (loadTexture)
}

// The bytes are not needed once tinygltf holds its own copy of the buffers.
void release(std::string& bytes) {
  std::string().swap(bytes);
}

}  // namespace

tinygltf::Model parseGltf(RawGltf& raw, bool binary, ExtensionNames& extensions) {
  if (raw.parsed) checkExtensions(extensionNames(raw), raw.path);
  checkDraco(raw);
  const std::optional<PreparedGltf> prepared = decodeMeshopt(raw);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignoreImages, nullptr);
  loader.SetFsCallbacks(tinygltfFileCallbacks(raw));  // external buffers: read once, charged
  std::string err;
  std::string warn;
  bool ok = false;
  const std::string base = raw.path.parent_path().string();
  if (!prepared) {  // the bytes read already, not the file again
    const auto* bytes = reinterpret_cast<const unsigned char*>(raw.file.data());
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes, static_cast<unsigned int>(raw.file.size()), base)
                : loader.LoadASCIIFromString(&model, &err, &warn, raw.text.c_str(),
                                             static_cast<unsigned int>(raw.text.size()), base);
  } else if (binary) {
    const std::vector<unsigned char> glb = glbBytes(prepared->json, prepared->bin);
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), static_cast<unsigned int>(glb.size()), base);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, prepared->json.c_str(),
                                    static_cast<unsigned int>(prepared->json.size()), base);
  }
  if (!ok) {
    // The error path may parse the JSON itself: a required extension we do not decode is named,
    // else tinygltf's complaint, with the extensions the file uses that we ignore.
    parseJson(raw);
    extensions = extensionNames(raw);
    checkExtensions(extensions, raw.path);
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    raw.fail("not a valid glTF file: " + (err.empty() ? std::string("parse error") : err) + extensionHint(extensions));
  }
  extensions = raw.parsed ? extensionNames(raw) : extensionNames(model);
  if (!raw.parsed) checkExtensions(extensions, raw.path);
  release(raw.file);
  release(raw.text);
  release(raw.bin);
  return model;
}

}  // namespace sparsemorph::gltf
