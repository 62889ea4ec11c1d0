#include "assets/gltf_raw.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "sparsemorph/error.h"
#include "util/base64.h"
#include "util/open_failure.h"

namespace sparsemorph::gltf {
namespace {

// The whole file, charged to `budget` (when given) before it is read.
std::string readBytes(const std::filesystem::path& path, HostBudget* budget) {
  std::ifstream in(path, std::ios::binary);
  if (!in || util::isDirectory(path)) throw Error(util::openFailure(path));
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (budget && !ec) budget->charge(size, "the file " + path.filename().string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

void RawGltf::fail(const std::string& what) const { throw Error(path.string() + ": " + what); }

const std::string& RawGltf::buffer(std::size_t index) {
  if (auto it = loaded_.find(index); it != loaded_.end()) return it->second;
  const nlohmann::json buffers = json.is_object() ? json.value("buffers", nlohmann::json::array()) : nlohmann::json::array();
  if (!buffers.is_array() || index >= buffers.size()) fail("buffer " + std::to_string(index) + " does not exist");
  const std::string uri = buffers[index].is_object() ? buffers[index].value("uri", "") : "";
  std::string bytes;
  if (uri.empty()) {
    if (index != 0 || bin.empty()) fail("buffer " + std::to_string(index) + " has no data");
    bytes = bin;
  } else if (uri.rfind("data:", 0) == 0) {
    if (budget) budget->charge(uri.size() / 4 * 3, "buffer " + std::to_string(index) + " (a data URI)");
    bytes = util::fromBase64(uri.substr(uri.find(',') + 1));
  } else {
    bytes = fileBytes(path.parent_path() / uri);
  }
  // The declared byteLength is the buffer, as tinygltf takes it: a longer BIN chunk or file is
  // cut to it (a view past it must not see bytes tinygltf does not), a shorter one is an error.
  const std::uint64_t declared = buffers[index].is_object() && buffers[index].contains("byteLength") &&
                                         buffers[index]["byteLength"].is_number_unsigned()
                                     ? buffers[index]["byteLength"].get<std::uint64_t>()
                                     : 0;
  if (declared > bytes.size()) {
    fail("buffer " + std::to_string(index) + " declares " + std::to_string(declared) + " bytes but holds " +
         std::to_string(bytes.size()));
  }
  bytes.resize(declared);
  return loaded_.emplace(index, std::move(bytes)).first->second;
}

const std::string& RawGltf::fileBytes(const std::filesystem::path& referenced) {
  const std::string key = referenced.lexically_normal().string();
  if (auto it = files_.find(key); it != files_.end()) return it->second;
  return files_.emplace(key, readBytes(referenced, budget)).first->second;
}

tinygltf::FsCallbacks tinygltfFileCallbacks(RawGltf& raw) {
  tinygltf::FsCallbacks callbacks{};
  callbacks.FileExists = tinygltf::FileExists;
  callbacks.ExpandFilePath = tinygltf::ExpandFilePath;
  callbacks.WriteWholeFile = tinygltf::WriteWholeFile;
  callbacks.user_data = &raw;
  callbacks.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
    try {
      const std::string& bytes = static_cast<RawGltf*>(user)->fileBytes(file);
      out->assign(bytes.begin(), bytes.end());
      return true;
    } catch (const Error& e) {
      if (err) *err += e.what();
      return false;
    }
  };
  return callbacks;
}

RawGltf readRawGltf(const std::filesystem::path& path, bool binary, HostBudget* budget) {
  RawGltf raw;
  raw.path = path;
  raw.budget = budget;
  raw.file = readBytes(path, budget);
  const std::string& bytes = raw.file;
  std::string text;
  if (!binary) {
    text = std::move(raw.file);  // a .gltf is its JSON text: one copy
  } else {
    std::uint32_t jsonLength = 0, binLength = 0;
    if (bytes.size() >= 20) std::memcpy(&jsonLength, bytes.data() + 12, 4);
    if (bytes.size() >= 20 && jsonLength <= bytes.size() - 20) {
      text = bytes.substr(20, jsonLength);
      const std::size_t binAt = 20 + std::size_t{jsonLength};
      if (bytes.size() >= binAt + 8) {
        std::memcpy(&binLength, bytes.data() + binAt, 4);
        if (binLength <= bytes.size() - binAt - 8) raw.bin = bytes.substr(binAt + 8, binLength);
      }
    }
  }
  // Parsed twice (here and by tinygltf), a JSON text takes up to ~45 times its size (measured on
  // a file of 10^6 targets: 15 MB of JSON, 663 MB resident), so that is charged first, parsed
  // once or twice.
  if (budget) budget->charge(48 * std::uint64_t(text.size()), "the JSON text (" + std::to_string(text.size()) + " bytes) parsed");
  raw.text = std::move(text);
  static const char* const kRawPasses[] = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                           "KHR_animation_pointer", "\\u"};
  for (const char* name : kRawPasses) {
    if (raw.text.find(name) != std::string::npos) {
      parseJson(raw);
      break;
    }
  }
  return raw;
}

void parseJson(RawGltf& raw) {
  if (raw.parsed) return;
  raw.json = nlohmann::json::parse(raw.text, nullptr, false);
  raw.parsed = true;
}

// A GLB container of `json` and `bin` (glTF 2.0, "Binary glTF Layout"), chunks padded to 4 bytes.
std::vector<unsigned char> glbBytes(std::string json, std::string bin) {
  while (json.size() % 4) json.push_back(' ');
  while (bin.size() % 4) bin.push_back('\0');
  std::vector<unsigned char> out;
  out.reserve(28 + json.size() + bin.size());  // the whole file: also keeps GCC 12's -Wstringop-overflow quiet
  auto u32 = [&](std::size_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<unsigned char>(v >> (8 * k)));
  };
  auto chunk = [&](const std::string& data, const char* type) {
    u32(data.size());
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data.begin(), data.end());
  };
  for (const char c : {'g', 'l', 'T', 'F'}) out.push_back(static_cast<unsigned char>(c));
  u32(2);
  u32(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size()));
  chunk(json, "JSON");
  if (!bin.empty()) chunk(bin, std::string("BIN\0", 4).c_str());
  return out;
}

}  // namespace sparsemorph::gltf
