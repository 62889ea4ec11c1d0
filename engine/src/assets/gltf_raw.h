#pragma once
// A glTF file as written, before tinygltf parses it: its JSON, the GLB's BIN chunk and its buffers
// on demand. The passes that tinygltf 2.7 cannot do right (meshopt, animation pointers, a check of
// Draco streams, required extensions) read it.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "assets/host_budget.h"

#include <nlohmann/json.hpp>

namespace sparsemorph::gltf {

struct RawGltf {
  std::filesystem::path path;
  nlohmann::json json;  // discarded (json.is_discarded()) when the text is not JSON: tinygltf says why
  std::string bin;      // the GLB's BIN chunk, or empty
  HostBudget* budget = nullptr;  // charged for every file read, when given

  [[noreturn]] void fail(const std::string& what) const;
  // The bytes of buffer `index` (the BIN chunk, a data URI or a file beside the asset); throws
  // naming the file for a buffer that does not exist or has no data.
  const std::string& buffer(std::size_t index);

 private:
  std::map<std::size_t, std::string> loaded_;
};

// Reads `path` (a .gltf, or a .glb when `binary`: "Binary glTF Layout", JSON chunk then BIN).
// Reads the file (and, on demand, its buffers), each charged to `budget` first when given.
RawGltf readRawGltf(const std::filesystem::path& path, bool binary, HostBudget* budget = nullptr);

// A GLB container of `json` and `bin` (glTF 2.0, "Binary glTF Layout"), chunks padded to 4 bytes;
// no BIN chunk when `bin` is empty. The loader's rewritten files and the bundled asset use it.
std::vector<unsigned char> glbBytes(std::string json, std::string bin);

}  // namespace sparsemorph::gltf
