#include "head_asset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sparsemorph/error.h>
#include <sparsemorph/assets/morph_asset.h>

#include "head_model.h"
#include "head_targets.h"
#include "head_texture.h"

namespace sparsemorph::assets {
namespace {

constexpr double kPi = std::numbers::pi;

// The looping 4-second animation: blinks, a slow smile, talking jaw, raised brows, a glance to
// the left. First key == last key.
float animatedWeight(const std::string& name, double t) {
  auto pulse = [&](double at, double width) { return std::max(0.0, 1.0 - std::fabs(t - at) / width); };
  const double phase = 2.0 * kPi * t / 4.0;
  const double smile = 0.5 - 0.5 * std::cos(phase);
  if (name == "eyeBlinkLeft" || name == "eyeBlinkRight") return static_cast<float>(pulse(1.0, 0.25) + pulse(3.0, 0.25));
  if (name == "mouthSmileLeft" || name == "mouthSmileRight") return static_cast<float>(smile);
  if (name == "cheekSquintLeft" || name == "cheekSquintRight") return static_cast<float>(0.4 * smile);
  if (name == "jawOpen") return static_cast<float>(0.45 * std::max(0.0, std::sin(2.0 * phase)));
  if (name == "browInnerUp") return static_cast<float>(0.8 * pulse(2.0, 0.75));
  if (name == "browOuterUpLeft" || name == "browOuterUpRight") return static_cast<float>(0.6 * pulse(2.0, 0.75));
  if (name == "eyeLookOutLeft" || name == "eyeLookInRight") return static_cast<float>(0.7 * pulse(2.6, 0.5));
  if (name == "mouthPucker") return static_cast<float>(-0.3 * pulse(3.5, 0.5));  // negative weights are legal
  return 0.0f;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw Error(path.string() + ": cannot be written");
}

std::string formatVec(const char* prefix, const glm::vec3& v) {
  char line[96];
  std::snprintf(line, sizeof line, "%s %.9g %.9g %.9g\n", prefix, v.x, v.y, v.z);
  return line;
}

}  // namespace

HeadAsset makeHeadAsset() {
  const head::HeadModel model = head::buildHeadModel();
  HeadAsset out;
  MorphMesh& mesh = out.mesh;
  mesh.name = "head";
  for (const auto& p : model.rest) mesh.positions.emplace_back(p);
  mesh.uvs = model.uvs;
  mesh.indices = model.indices;
  mesh.normals = computeSmoothNormals(mesh.positions, mesh.indices);  // welded across the seam
  // OBJ `v` lines: every render vertex but the uv seam's copies, which share column 0's.
  for (std::size_t v = 0; v < model.roles.size(); ++v) {
    const head::VertexRole& r = model.roles[v];
    const bool seam = r.part == head::Part::Skin && r.row >= 0 && !r.lower && v == model.skin(r.row, model.columns);
    if (seam) {
      out.objPosition.push_back(out.objPosition[model.skin(r.row, 0)]);
    } else {
      out.objPosition.push_back(static_cast<std::uint32_t>(out.objPositions.size()));
      out.objPositions.push_back(mesh.positions[v]);
    }
  }
  std::vector<std::string> names;
  for (const head::HeadTarget& target : head::arkitTargets(model)) {
    std::vector<glm::vec3> morphed(target.positions.begin(), target.positions.end());
    const std::vector<glm::vec3> normals = computeSmoothNormals(morphed, mesh.indices);
    std::vector<glm::vec3> dp(mesh.vertexCount());
    std::vector<glm::vec3> dn(mesh.vertexCount());
    std::vector<glm::vec3> unique(out.objPositions.size());
    for (std::size_t v = 0; v < dp.size(); ++v) {
      dp[v] = morphed[v] - mesh.positions[v];
      dn[v] = normals[v] - mesh.normals[v];
      unique[out.objPosition[v]] = morphed[v];
    }
    mesh.targets.push_back(sparseTargetFromDeltas(target.name, mesh.vertexCount(), dp, dn, {.source = "head"}));
    out.objTargetPositions.push_back(std::move(unique));
    names.push_back(target.name);
  }
  for (int k = 0; k <= 32; ++k) {
    const double t = 4.0 * k / 32;
    out.animationTimes.push_back(static_cast<float>(t));
    std::vector<float> w;
    for (const std::string& name : names) w.push_back(animatedWeight(name, k == 32 ? 0.0 : t));
    out.animationWeights.push_back(std::move(w));
  }
  out.texturePng = head::headTexturePng(model);
  validate(mesh);
  return out;
}

namespace {

// GLB container (glTF 2.0 spec, "Binary glTF Layout"): header, JSON chunk, BIN chunk.
std::string glbFile(std::string text, const std::vector<unsigned char>& bin) {
  while (text.size() % 4) text.push_back(' ');
  std::string glb;
  auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  glb.append("glTF");
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  u32(static_cast<std::uint32_t>(text.size()));
  glb.append("JSON");
  glb += text;
  u32(static_cast<std::uint32_t>(bin.size()));
  glb.append("BIN", 4);  // "BIN\0"
  glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  return glb;
}

// OBJ set: unique positions as `v`, seams through `vt`; targets hold `v` lines only (same order).
void writeObjSet(const HeadAsset& asset, const std::filesystem::path& directory) {
  const MorphMesh& mesh = asset.mesh;
  std::string obj = "# sparsemorph bundled head (generated by assets/generator); targets in targets/\n";
  for (const auto& p : asset.objPositions) obj += formatVec("v", p);
  std::vector<glm::vec3> uniqueNormals(asset.objPositions.size());
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) uniqueNormals[asset.objPosition[v]] = mesh.normals[v];
  char line[96];
  for (const auto& t : mesh.uvs) {
    std::snprintf(line, sizeof line, "vt %.9g %.9g\n", t.x, t.y);
    obj += line;
  }
  for (const auto& n : uniqueNormals) obj += formatVec("vn", n);
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    obj += "f";
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t r = mesh.indices[i + k];
      const std::uint32_t p = asset.objPosition[r] + 1;
      std::snprintf(line, sizeof line, " %u/%u/%u", p, r + 1, p);
      obj += line;
    }
    obj += "\n";
  }
  writeText(directory / "head.obj", obj);
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    std::string target = "# target '" + mesh.targets[t].name + "' of head.obj: the base's faces apply\n";
    for (const auto& p : asset.objTargetPositions[t]) target += formatVec("v", p);
    writeText(directory / "targets" / (mesh.targets[t].name + ".obj"), target);
  }
}

using json = nlohmann::ordered_json;

// One binary buffer with its buffer views and accessors, built in order.
struct GlbBuffers {
  std::vector<unsigned char> bin;
  json views = json::array();
  json accessors = json::array();

  void align4() {
    while (bin.size() % 4) bin.push_back(0);
  }
  int addView(const void* data, std::size_t bytes) {
    align4();
    views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}});
    const auto* p = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    return static_cast<int>(views.size() - 1);
  }
  int addAccessor(json accessor) {
    accessors.push_back(std::move(accessor));
    return static_cast<int>(accessors.size() - 1);
  }
  static void minMax(const std::vector<glm::vec3>& values, json& acc) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const auto& v : values) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    if (values.empty()) lo = hi = glm::vec3(0.0f);
    acc["min"] = {lo.x, lo.y, lo.z};
    acc["max"] = {hi.x, hi.y, hi.z};
  }
  int addVec3(const std::vector<glm::vec3>& values, bool bounds) {
    json acc = {{"bufferView", addView(values.data(), values.size() * 12)}, {"componentType", 5126},
                {"count", values.size()}, {"type", "VEC3"}};
    if (bounds) minMax(values, acc);
    return addAccessor(std::move(acc));
  }
};

// Targets as sparse accessors with no bufferView: only moved vertices are stored. Returns the
// primitive's targets and their names.
std::pair<json, json> addTargets(GlbBuffers& b, const MorphMesh& mesh) {
  json targets = json::array();
  json names = json::array();
  for (const MorphTarget& t : mesh.targets) {
    json target;
    for (const bool isNormal : {false, true}) {
      std::vector<std::uint16_t> which;
      std::vector<glm::vec3> values;
      for (const SparseDelta& d : t.deltas) {
        const glm::vec3 v = isNormal ? d.normal : d.position;
        if (v != glm::vec3(0.0f)) {
          which.push_back(static_cast<std::uint16_t>(d.vertex));
          values.push_back(v);
        }
      }
      json acc = {{"componentType", 5126}, {"count", mesh.vertexCount()}, {"type", "VEC3"}};
      if (!which.empty()) {
        const int iv = b.addView(which.data(), which.size() * 2);
        const int vv = b.addView(values.data(), values.size() * 12);
        acc["sparse"] = {{"count", which.size()},
                         {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                         {"values", {{"bufferView", vv}}}};
      }
      if (!isNormal) {
        values.push_back(glm::vec3(0.0f));  // the dense part is zero: bounds include it
        GlbBuffers::minMax(values, acc);
      }
      target[isNormal ? "NORMAL" : "POSITION"] = b.addAccessor(std::move(acc));
    }
    targets.push_back(target);
    names.push_back(t.name);
  }
  return {targets, names};
}

// The looping weights animation's times and values accessors; returns the index of the first.
int addAnimation(GlbBuffers& b, const HeadAsset& asset) {
  const int times =
      b.addAccessor({{"bufferView", b.addView(asset.animationTimes.data(), asset.animationTimes.size() * 4)},
                     {"componentType", 5126}, {"count", asset.animationTimes.size()}, {"type", "SCALAR"},
                     {"min", {asset.animationTimes.front()}}, {"max", {asset.animationTimes.back()}}});
  std::vector<float> flat;
  for (const auto& key : asset.animationWeights) flat.insert(flat.end(), key.begin(), key.end());
  b.addAccessor({{"bufferView", b.addView(flat.data(), flat.size() * 4)}, {"componentType", 5126},
                 {"count", flat.size()}, {"type", "SCALAR"}});
  return times;
}

}  // namespace

void writeHeadAsset(const HeadAsset& asset, const std::filesystem::path& directory) {
  const MorphMesh& mesh = asset.mesh;
  GlbBuffers b;
  const int position = b.addVec3(mesh.positions, true);
  const int normal = b.addVec3(mesh.normals, false);
  const int uv = b.addAccessor({{"bufferView", b.addView(mesh.uvs.data(), mesh.uvs.size() * 8)},
                                {"componentType", 5126}, {"count", mesh.uvs.size()}, {"type", "VEC2"}});
  if (mesh.vertexCount() > 65535) throw Error("head: more vertices than 16-bit indices address");
  std::vector<std::uint16_t> indices(mesh.indices.begin(), mesh.indices.end());
  const int index = b.addAccessor({{"bufferView", b.addView(indices.data(), indices.size() * 2)},
                                   {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}});
  const auto [targets, names] = addTargets(b, mesh);
  const int times = addAnimation(b, asset);
  const int image = b.addView(asset.texturePng.data(), asset.texturePng.size());
  b.align4();

  const json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "sparsemorph assets/generator (make_head_asset)"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"name", "head"}, {"mesh", 0}}}},
      {"meshes", {{{"name", "head"},
                   {"primitives", {{{"attributes", {{"POSITION", position}, {"NORMAL", normal}, {"TEXCOORD_0", uv}}},
                                    {"indices", index}, {"material", 0}, {"targets", targets}}}},
                   {"weights", std::vector<float>(mesh.targetCount(), 0.0f)},
                   {"extras", {{"targetNames", names}}}}}},
      {"animations", {{{"name", "loop"},
                       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}},
                       {"samplers", {{{"input", times}, {"output", times + 1}, {"interpolation", "LINEAR"}}}}}}},
      {"materials", {{{"name", "head"},
                      {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.6}}}}}},
      {"textures", {{{"sampler", 0}, {"source", 0}}}},
      {"images", {{{"bufferView", image}, {"mimeType", "image/png"}}}},
      {"samplers", {{{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}}},  // linear, clamp
      {"buffers", {{{"byteLength", b.bin.size()}}}},
      {"bufferViews", b.views},
      {"accessors", b.accessors},
  };
  std::filesystem::create_directories(directory / "targets");
  writeText(directory / "head.glb", glbFile(gltf.dump(), b.bin));
  writeObjSet(asset, directory);
}

}  // namespace sparsemorph::assets
