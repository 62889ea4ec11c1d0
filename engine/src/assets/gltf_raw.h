#pragma once
// A glTF file as written, before tinygltf parses it: its JSON, the GLB's BIN chunk and its buffers
// on demand. The passes that tinygltf 2.7 cannot do right (meshopt, animation pointers, a check of
// Draco streams, required extensions) read it.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "assets/host_budget.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

namespace sparsemorph::gltf {

struct RawGltf {
  std::filesystem::path path;
  std::string file;     // a GLB's bytes as read (empty for a .gltf)
  std::string text;     // the JSON text (a .gltf's bytes, or a GLB's JSON chunk)
  // Parsed only where a raw pass needs it (parseJson): null otherwise, discarded
  // (json.is_discarded()) when the text is not JSON (tinygltf says why).
  nlohmann::json json;
  bool parsed = false;
  std::string bin;      // the GLB's BIN chunk, or empty
  HostBudget* budget = nullptr;  // charged for every file read, when given

  [[noreturn]] void fail(const std::string& what) const;
  // The bytes of buffer `index` (the BIN chunk, a data URI or a file beside the asset); throws
  // naming the file for a buffer that does not exist or has no data.
  const std::string& buffer(std::size_t index);
  // The bytes of a file the asset refers to (an external buffer), read once and charged to the
  // budget: tinygltf's reads come here too (tinygltfFileCallbacks), so no file is read twice.
  const std::string& fileBytes(const std::filesystem::path& referenced);

 private:
  std::map<std::size_t, std::string> loaded_;
  std::map<std::string, std::string> files_;  // by lexically normal path
};

// tinygltf's file callbacks over `raw`: its external buffers are served by RawGltf::fileBytes.
tinygltf::FsCallbacks tinygltfFileCallbacks(RawGltf& raw);

// Reads `path` (a .gltf, or a .glb when `binary`: "Binary glTF Layout", JSON chunk then BIN).
// Reads the file (and, on demand, its buffers), each charged to `budget` first when given. The
// JSON is parsed here only when the text names an extension a raw pass reads (Draco, meshopt,
// animation pointers) or escapes a character (which could spell one): every other file is parsed
// once, by tinygltf.
RawGltf readRawGltf(const std::filesystem::path& path, bool binary, HostBudget* budget = nullptr);
// Parses raw.text into raw.json unless it was parsed already.
void parseJson(RawGltf& raw);

// A GLB container of `json` and `bin` (glTF 2.0, "Binary glTF Layout"), chunks padded to 4 bytes;
// no BIN chunk when `bin` is empty. The loader's rewritten files and the bundled asset use it.
std::vector<unsigned char> glbBytes(std::string json, std::string bin);

}  // namespace sparsemorph::gltf
