// EXT_meshopt_compression (github.com/KhronosGroup/glTF, extensions/2.0/Vendor/
// EXT_meshopt_compression): buffer views whose bytes are meshoptimizer-encoded in another buffer,
// with an optional "fallback" buffer that holds no data. tinygltf 2.7 neither decodes them nor
// accepts the fallback buffer, so before it parses the file every such view is decoded here with
// Debian's libmeshoptimizer-dev (meshopt_decode*, then its filter) into a buffer of its own, and
// the JSON is rewritten to point at it. Every source range, count and stride is checked first.
#include <cstring>

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include "assets/gltf_raw.h"
#include "assets/gltf_scene.h"
#include "util/base64.h"
#include "sparsemorph/error.h"

namespace sparsemorph::gltf {
namespace {

using json = nlohmann::json;
constexpr const char* kExtension = "EXT_meshopt_compression";
constexpr std::uint64_t kMaxDecodedBytes = 1ull << 30;

// The decoded bytes of one compressed view, filter applied.
std::string decodeView(RawGltf& source, std::size_t v, const json& ext) {
  const std::string where = "bufferView " + std::to_string(v) + " (" + kExtension + ")";
  const std::uint64_t count = ext.value("count", 0ull), stride = ext.value("byteStride", 0ull);
  const std::uint64_t offset = ext.value("byteOffset", 0ull), length = ext.value("byteLength", 0ull);
  const std::string mode = ext.value("mode", ""), filter = ext.value("filter", "NONE");
  if (stride == 0 || stride > 256 || count == 0 || count * stride > kMaxDecodedBytes) {
    source.fail(where + " has count " + std::to_string(count) + " and byteStride " + std::to_string(stride) + ", out of range");
  }
  const std::string& bytes = source.buffer(ext.value("buffer", 0ull));
  if (offset > bytes.size() || length > bytes.size() - offset) {
    source.fail(where + " reads bytes " + std::to_string(offset) + " to " + std::to_string(offset + length) +
                " of a buffer of " + std::to_string(bytes.size()));
  }
  std::string out(count * stride, '\0');
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  int rc = -1;
  if (mode == "ATTRIBUTES" && stride % 4 == 0) rc = meshopt_decodeVertexBuffer(out.data(), count, stride, in, length);
  else if (mode == "TRIANGLES" && (stride == 2 || stride == 4) && count % 3 == 0) rc = meshopt_decodeIndexBuffer(out.data(), count, stride, in, length);
  else if (mode == "INDICES" && (stride == 2 || stride == 4)) rc = meshopt_decodeIndexSequence(out.data(), count, stride, in, length);
  else source.fail(where + " has mode '" + mode + "' with byteStride " + std::to_string(stride) + ", which the extension does not allow");
  if (rc != 0) source.fail(where + ": the " + mode + " data does not decode (meshopt error " + std::to_string(rc) + ")");
  if (filter == "OCTAHEDRAL" && (stride == 4 || stride == 8)) meshopt_decodeFilterOct(out.data(), count, stride);
  else if (filter == "QUATERNION" && stride == 8) meshopt_decodeFilterQuat(out.data(), count, stride);
  else if (filter == "EXPONENTIAL" && stride % 4 == 0) meshopt_decodeFilterExp(out.data(), count, stride);
  else if (filter != "NONE") source.fail(where + " has filter '" + filter + "' with byteStride " + std::to_string(stride) + ", which the extension does not allow");
  return out;
}

void dropExtension(json& gltf, const char* key) {
  if (!gltf.contains(key) || !gltf[key].is_array()) return;
  json kept = json::array();
  for (const auto& e : gltf[key]) if (e != kExtension) kept.push_back(e);
  gltf[key] = kept;
}

}  // namespace

std::optional<PreparedGltf> decodeMeshopt(RawGltf& raw) {
  if (!raw.json.is_object() || !raw.json.contains("bufferViews") || !raw.json["bufferViews"].is_array()) return std::nullopt;
  json gltf = raw.json;
  std::string decoded;
  json& views = gltf["bufferViews"];
  const std::size_t decodedBuffer = gltf.value("buffers", json::array()).size();
  bool any = false;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!views[v].contains("extensions") || !views[v]["extensions"].contains(kExtension)) continue;
    const std::string data = decodeView(raw, v, views[v]["extensions"][kExtension]);
    while (decoded.size() % 4) decoded.push_back('\0');
    views[v]["buffer"] = decodedBuffer;
    views[v]["byteOffset"] = decoded.size();
    views[v]["byteLength"] = data.size();
    views[v]["extensions"].erase(kExtension);
    decoded += data;
    any = true;
  }
  if (!any) return std::nullopt;
  for (json& buffer : gltf["buffers"]) {  // fallback buffers hold nothing: a byte stands in for them
    const bool fallback = buffer.contains("extensions") && buffer["extensions"].contains(kExtension);
    if (fallback && !buffer.contains("uri")) buffer = {{"byteLength", 1}, {"uri", "data:application/octet-stream;base64,AA=="}};
  }
  gltf["buffers"].push_back({{"byteLength", decoded.size()}, {"uri", "data:application/octet-stream;base64," + util::toBase64(decoded)}});
  dropExtension(gltf, "extensionsRequired");
  dropExtension(gltf, "extensionsUsed");
  return PreparedGltf{gltf.dump(), raw.bin};
}

}  // namespace sparsemorph::gltf
