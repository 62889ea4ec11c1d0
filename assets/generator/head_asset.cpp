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

namespace sparsemorph::assets {
namespace {

constexpr int kColumns = 160;     // around the head; the uv seam adds one duplicated column
constexpr int kRows = 150;        // pole to pole, poles excluded (each gets one cap vertex)
constexpr double kScale = 0.1;    // metres: a head about 0.22 m tall
constexpr double kPi = std::numbers::pi;

glm::dvec3 direction(double theta, double phi) {  // theta from +y (top), phi around; +z is the face
  return {std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
}

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
}

// A smooth bump of angular radius `radius` that is exactly zero outside it (so targets are sparse).
double falloff(const glm::dvec3& d, const glm::dvec3& center, double radius) {
  const double a = angleBetween(d, center) / radius;
  return a >= 1.0 ? 0.0 : (1.0 - a * a) * (1.0 - a * a);
}

double gaussian(const glm::dvec3& d, const glm::dvec3& center, double sigma) {
  const double a = angleBetween(d, center) / sigma;
  return std::exp(-0.5 * a * a);
}

glm::dvec3 headSurface(const glm::dvec3& d) {
  double r = 1.0;
  r += 0.22 * gaussian(d, {0, -0.08, 1}, 0.11);                                    // nose
  r -= 0.07 * gaussian(d, {0.36, 0.22, 0.9}, 0.11) + 0.07 * gaussian(d, {-0.36, 0.22, 0.9}, 0.11);  // eye sockets
  r += 0.08 * gaussian(d, {0, -0.75, 0.66}, 0.2);                                  // chin
  r += 0.10 * gaussian(d, {1, 0.05, -0.05}, 0.09) + 0.10 * gaussian(d, {-1, 0.05, -0.05}, 0.09);  // ears
  const glm::dvec3 p = d * r;
  return {p.x * 0.80 * kScale, p.y * 1.10 * kScale, p.z * 0.95 * kScale};
}

struct TargetShape {
  const char* name;
  glm::dvec3 center;   // direction on the unit sphere
  double radius;       // radians
  glm::dvec3 offset;   // metres at full falloff
};

// Localized shapes in the spirit of facial action units; +x is the head's left.
const TargetShape kTargets[] = {
    {"blink_L", {0.36, 0.26, 0.9}, 0.24, {0, -0.006, 0.002}},
    {"blink_R", {-0.36, 0.26, 0.9}, 0.24, {0, -0.006, 0.002}},
    {"eye_wide_L", {0.36, 0.3, 0.88}, 0.3, {0, 0.004, 0.001}},
    {"eye_wide_R", {-0.36, 0.3, 0.88}, 0.3, {0, 0.004, 0.001}},
    {"squint_L", {0.38, 0.14, 0.9}, 0.27, {0, 0.003, 0.002}},
    {"squint_R", {-0.38, 0.14, 0.9}, 0.27, {0, 0.003, 0.002}},
    {"brow_up_L", {0.34, 0.45, 0.82}, 0.36, {0, 0.008, 0.001}},
    {"brow_up_R", {-0.34, 0.45, 0.82}, 0.36, {0, 0.008, 0.001}},
    {"brow_down_L", {0.34, 0.45, 0.82}, 0.36, {-0.002, -0.006, 0.002}},
    {"brow_down_R", {-0.34, 0.45, 0.82}, 0.36, {0.002, -0.006, 0.002}},
    {"brow_inner_up", {0, 0.42, 0.9}, 0.33, {0, 0.007, 0}},
    {"cheek_puff_L", {0.55, -0.3, 0.78}, 0.45, {0.008, 0, 0.004}},
    {"cheek_puff_R", {-0.55, -0.3, 0.78}, 0.45, {-0.008, 0, 0.004}},
    {"nose_sneer_L", {0.12, 0.0, 0.99}, 0.21, {0.001, 0.004, 0.001}},
    {"nose_sneer_R", {-0.12, 0.0, 0.99}, 0.21, {-0.001, 0.004, 0.001}},
    {"smile_L", {0.28, -0.42, 0.86}, 0.33, {0.006, 0.006, -0.002}},
    {"smile_R", {-0.28, -0.42, 0.86}, 0.33, {-0.006, 0.006, -0.002}},
    {"frown_L", {0.28, -0.42, 0.86}, 0.33, {0.002, -0.006, 0}},
    {"frown_R", {-0.28, -0.42, 0.86}, 0.33, {-0.002, -0.006, 0}},
    {"mouth_left", {0, -0.42, 0.9}, 0.45, {0.008, 0, 0}},
    {"mouth_right", {0, -0.42, 0.9}, 0.45, {-0.008, 0, 0}},
    {"lip_pucker", {0, -0.42, 0.9}, 0.3, {0, 0, 0.01}},
    {"lips_part", {0, -0.45, 0.9}, 0.18, {0, -0.004, 0}},
    {"jaw_open", {0, -0.7, 0.7}, 0.6, {0, -0.022, -0.006}},
    {"jaw_left", {0, -0.7, 0.7}, 0.6, {0.01, 0, 0}},
    {"jaw_right", {0, -0.7, 0.7}, 0.6, {-0.01, 0, 0}},
    {"chin_raise", {0, -0.8, 0.6}, 0.45, {0, 0.006, 0.003}},
};

// The looping 4-second animation: blinks, a slow smile, talking jaw, brows. First key == last key.
float animatedWeight(const std::string& name, double t) {
  auto pulse = [&](double at, double width) { return std::max(0.0, 1.0 - std::fabs(t - at) / width); };
  const double phase = 2.0 * kPi * t / 4.0;
  if (name == "blink_L" || name == "blink_R") return static_cast<float>(pulse(1.0, 0.25) + pulse(3.0, 0.25));
  if (name == "smile_L" || name == "smile_R") return static_cast<float>(0.5 - 0.5 * std::cos(phase));
  if (name == "jaw_open") return static_cast<float>(0.6 * std::max(0.0, std::sin(2.0 * phase)));
  if (name == "brow_up_L" || name == "brow_up_R") return static_cast<float>(0.8 * pulse(2.0, 0.75));
  if (name == "lip_pucker") return static_cast<float>(-0.3 * pulse(3.5, 0.5));  // negative weights are legal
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
  HeadAsset out;
  // Unique positions: kRows x kColumns grid, then the two poles.
  std::vector<glm::dvec3> dirs;
  for (int r = 0; r < kRows; ++r) {
    const double theta = kPi * (r + 1) / (kRows + 1);
    for (int c = 0; c < kColumns; ++c) dirs.push_back(direction(theta, 2.0 * kPi * c / kColumns));
  }
  dirs.push_back({0, 1, 0});
  dirs.push_back({0, -1, 0});
  const auto top = static_cast<std::uint32_t>(kRows * kColumns);
  const std::uint32_t bottom = top + 1;
  for (const auto& d : dirs) out.objPositions.push_back(glm::vec3(headSurface(d)));

  // Render vertices: (kColumns + 1) per row, the last column repeating the first with u = 1.
  MorphMesh& mesh = out.mesh;
  mesh.name = "head";
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c <= kColumns; ++c) {
      out.objPosition.push_back(static_cast<std::uint32_t>(r * kColumns + c % kColumns));
      mesh.uvs.emplace_back(static_cast<float>(c) / kColumns, static_cast<float>(r + 1) / (kRows + 1));
    }
  }
  out.objPosition.push_back(top);
  mesh.uvs.emplace_back(0.5f, 0.0f);
  out.objPosition.push_back(bottom);
  mesh.uvs.emplace_back(0.5f, 1.0f);
  const auto renderTop = static_cast<std::uint32_t>(kRows * (kColumns + 1));
  const std::uint32_t renderBottom = renderTop + 1;
  for (std::uint32_t p : out.objPosition) mesh.positions.push_back(out.objPositions[p]);
  auto at = [](int r, int c) { return static_cast<std::uint32_t>(r * (kColumns + 1) + c); };
  for (int r = 0; r + 1 < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {  // counter-clockwise seen from outside
      mesh.indices.insert(mesh.indices.end(), {at(r, c), at(r + 1, c), at(r, c + 1), at(r, c + 1), at(r + 1, c), at(r + 1, c + 1)});
    }
  }
  for (int c = 0; c < kColumns; ++c) {
    mesh.indices.insert(mesh.indices.end(), {renderTop, at(0, c), at(0, c + 1)});
    mesh.indices.insert(mesh.indices.end(), {renderBottom, at(kRows - 1, c + 1), at(kRows - 1, c)});
  }
  mesh.normals = computeSmoothNormals(mesh.positions, mesh.indices);  // welded across the seam

  for (const TargetShape& shape : kTargets) {
    std::vector<glm::vec3> unique(out.objPositions.size());
    for (std::size_t p = 0; p < dirs.size(); ++p) {
      unique[p] = out.objPositions[p] + glm::vec3(falloff(dirs[p], shape.center, shape.radius) * shape.offset);
    }
    std::vector<glm::vec3> morphed(mesh.vertexCount());
    for (std::size_t v = 0; v < morphed.size(); ++v) morphed[v] = unique[out.objPosition[v]];
    const std::vector<glm::vec3> normals = computeSmoothNormals(morphed, mesh.indices);
    std::vector<glm::vec3> dp(mesh.vertexCount());
    std::vector<glm::vec3> dn(mesh.vertexCount());
    for (std::size_t v = 0; v < dp.size(); ++v) {
      dp[v] = morphed[v] - mesh.positions[v];
      dn[v] = normals[v] - mesh.normals[v];
    }
    mesh.targets.push_back(sparseTargetFromDeltas(shape.name, mesh.vertexCount(), dp, dn, {.source = "head"}));
    out.objTargetPositions.push_back(std::move(unique));
  }
  for (int k = 0; k <= 32; ++k) {
    const double t = 4.0 * k / 32;
    out.animationTimes.push_back(static_cast<float>(t));
    std::vector<float> w;
    for (const TargetShape& shape : kTargets) w.push_back(animatedWeight(shape.name, k == 32 ? 0.0 : t));
    out.animationWeights.push_back(std::move(w));
  }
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
  std::vector<std::uint16_t> indices(mesh.indices.begin(), mesh.indices.end());
  const int index = b.addAccessor({{"bufferView", b.addView(indices.data(), indices.size() * 2)},
                                   {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}});
  const auto [targets, names] = addTargets(b, mesh);
  const int times = addAnimation(b, asset);
  b.align4();

  const json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "sparsemorph assets/generator (make_head_asset)"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"name", "head"}, {"mesh", 0}}}},
      {"meshes", {{{"name", "head"},
                   {"primitives", {{{"attributes", {{"POSITION", position}, {"NORMAL", normal}, {"TEXCOORD_0", uv}}},
                                    {"indices", index}, {"targets", targets}}}},
                   {"weights", std::vector<float>(mesh.targetCount(), 0.0f)},
                   {"extras", {{"targetNames", names}}}}}},
      {"animations", {{{"name", "loop"},
                       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}},
                       {"samplers", {{{"input", times}, {"output", times + 1}, {"interpolation", "LINEAR"}}}}}}},
      {"buffers", {{{"byteLength", b.bin.size()}}}},
      {"bufferViews", b.views},
      {"accessors", b.accessors},
  };
  std::filesystem::create_directories(directory / "targets");
  writeText(directory / "head.glb", glbFile(gltf.dump(), b.bin));
  writeObjSet(asset, directory);
}

}  // namespace sparsemorph::assets
