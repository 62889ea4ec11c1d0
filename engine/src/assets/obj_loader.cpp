// OBJ target sets (the classic blend-shape workflow): a base OBJ and one OBJ per target with the
// same `v` lines in the same order. Parses v, vt, vn and f (polygons, negative indices); other
// statements (o, g, s, usemtl, mtllib, l, p) are ignored.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "assets/host_budget.h"
#include "sparsemorph/error.h"
#include "sparsemorph/assets/load_asset.h"
#include "util/open_failure.h"

namespace sparsemorph {
namespace {

struct ObjCorner {
  std::uint32_t v = 0;
  std::int64_t vt = -1;
  std::int64_t vn = -1;
  bool operator<(const ObjCorner& o) const { return std::tie(v, vt, vn) < std::tie(o.v, o.vt, o.vn); }
};

struct ObjFile {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec2> uvs;
  std::vector<glm::vec3> normals;
  std::vector<ObjCorner> corners;  // triangulated: three per triangle
};

[[noreturn]] void failAt(const std::string& file, std::size_t line, const std::string& what) {
  throw Error(file + ":" + std::to_string(line) + ": " + what);
}

float parseFloat(std::string_view token, const std::string& file, std::size_t line) {
  float value = 0.0f;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) {
    failAt(file, line, "'" + std::string(token) + "' is not a number");
  }
  if (!std::isfinite(value) || std::fabs(value) > MeshLimits::maxAbsValue) {
    failAt(file, line, "value " + std::string(token) + " is NaN, Inf or absurdly large");
  }
  return value;
}

// OBJ indices are 1-based; negative ones count back from the latest element.
std::int64_t resolveIndex(std::string_view token, std::size_t available, const char* what, const std::string& file,
                          std::size_t line) {
  long long raw = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), raw);
  if (ec != std::errc() || end != token.data() + token.size() || raw == 0) {
    failAt(file, line, "bad " + std::string(what) + " index '" + std::string(token) + "'");
  }
  const long long index = raw > 0 ? raw - 1 : static_cast<long long>(available) + raw;
  if (index < 0 || static_cast<std::size_t>(index) >= available) {
    failAt(file, line, std::string(what) + " index " + std::to_string(raw) + " is out of range (" +
                           std::to_string(available) + " defined so far)");
  }
  return index;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

// Charged before parsing: the file's size twice over covers what its lines parse into (a `v` line
// of ~25 characters becomes 12 bytes of position, a face corner of ~6 becomes 12 of indices).
ObjFile parseObj(const std::filesystem::path& path, HostBudget& budget) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in || util::isDirectory(path)) throw Error(util::openFailure(path));
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec) budget.charge(2 * std::uint64_t(size), "the OBJ file " + path.filename().string());
  ObjFile obj;
  std::string text;
  std::size_t lineNo = 0;
  while (std::getline(in, text)) {
    ++lineNo;
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    const auto tokens = split(text);
    if (tokens.empty()) continue;
    const std::string_view kind = tokens[0];
    if (kind == "v") {
      if (tokens.size() < 4) failAt(file, lineNo, "a 'v' line needs x y z");
      obj.positions.emplace_back(parseFloat(tokens[1], file, lineNo), parseFloat(tokens[2], file, lineNo),
                                 parseFloat(tokens[3], file, lineNo));
      if (obj.positions.size() > MeshLimits::maxVertices) failAt(file, lineNo, "more vertices than the limit");
    } else if (kind == "vt") {
      if (tokens.size() < 2) failAt(file, lineNo, "a 'vt' line needs u [v]");
      obj.uvs.emplace_back(parseFloat(tokens[1], file, lineNo), tokens.size() > 2 ? parseFloat(tokens[2], file, lineNo) : 0.0f);
    } else if (kind == "vn") {
      if (tokens.size() < 4) failAt(file, lineNo, "a 'vn' line needs x y z");
      obj.normals.emplace_back(parseFloat(tokens[1], file, lineNo), parseFloat(tokens[2], file, lineNo),
                               parseFloat(tokens[3], file, lineNo));
    } else if (kind == "f") {
      if (tokens.size() < 4) failAt(file, lineNo, "a face needs at least 3 vertices");
      std::vector<ObjCorner> polygon;
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view t = tokens[k];
        const std::size_t s1 = t.find('/');
        ObjCorner c;
        c.v = static_cast<std::uint32_t>(resolveIndex(t.substr(0, s1), obj.positions.size(), "vertex", file, lineNo));
        if (s1 != std::string_view::npos) {
          const std::size_t s2 = t.find('/', s1 + 1);
          const std::string_view vt = t.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
          if (!vt.empty()) c.vt = resolveIndex(vt, obj.uvs.size(), "texture coordinate", file, lineNo);
          if (s2 != std::string_view::npos) c.vn = resolveIndex(t.substr(s2 + 1), obj.normals.size(), "normal", file, lineNo);
        }
        polygon.push_back(c);
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {  // fan triangulation
        obj.corners.insert(obj.corners.end(), {polygon[0], polygon[k], polygon[k + 1]});
      }
    }
  }
  if (obj.positions.empty()) throw Error(file + ": no vertices ('v' lines)");
  return obj;
}

// Triangles in `v` index space.
std::vector<std::uint32_t> positionTriangles(const ObjFile& obj) {
  std::vector<std::uint32_t> out(obj.corners.size());
  for (std::size_t i = 0; i < obj.corners.size(); ++i) out[i] = obj.corners[i].v;
  return out;
}

}  // namespace

MorphAsset loadObjTargetSet(const std::filesystem::path& basePath, std::span<const std::filesystem::path> targets,
                            const LoadOptions& loadOptions) {
  HostBudget budget(basePath.string(), loadOptions.hostBytes);
  const ObjFile base = parseObj(basePath, budget);
  const std::string baseFile = basePath.string();
  const std::vector<std::uint32_t> triangles = positionTriangles(base);
  const std::vector<glm::vec3> baseSmooth = computeSmoothNormals(base.positions, triangles);

  // Render vertices: one per distinct (v, vt, vn) corner, in order of first use.
  AssetPrimitive prim;
  MorphMesh& mesh = prim.geometry;
  mesh.name = baseFile;
  std::map<ObjCorner, std::uint32_t> vertexOf;
  bool anyFileNormals = false;
  for (const ObjCorner& c : base.corners) {
    auto [it, inserted] = vertexOf.try_emplace(c, static_cast<std::uint32_t>(mesh.positions.size()));
    if (inserted) {
      mesh.positions.push_back(base.positions[c.v]);
      mesh.normals.push_back(c.vn >= 0 ? base.normals[static_cast<std::size_t>(c.vn)] : baseSmooth[c.v]);
      anyFileNormals = anyFileNormals || c.vn >= 0;
      if (c.vt >= 0) mesh.uvs.push_back(base.uvs[static_cast<std::size_t>(c.vt)]);
      prim.sourcePositions.push_back(c.v);
    }
    mesh.indices.push_back(it->second);
  }
  // `v` lines that no face uses still become vertices, so a baked pose keeps the base's `v` lines.
  std::vector<std::uint8_t> used(base.positions.size(), 0);
  for (std::uint32_t v : prim.sourcePositions) used[v] = 1;
  for (std::uint32_t v = 0; v < base.positions.size(); ++v) {
    if (used[v]) continue;
    mesh.positions.push_back(base.positions[v]);
    mesh.normals.push_back(baseSmooth[v]);
    if (!mesh.uvs.empty()) mesh.uvs.emplace_back(0.0f);
    prim.sourcePositions.push_back(v);
  }
  if (mesh.uvs.size() != mesh.positions.size()) mesh.uvs.clear();  // uvs on some faces only: dropped
  prim.normalsComputed = !anyFileNormals;
  prim.sourcePositionCount = static_cast<std::uint32_t>(base.positions.size());

  MorphAsset asset;
  asset.source = baseFile;
  AssetMesh assetMesh;
  assetMesh.name = basePath.stem().string();
  const auto vertexCount = static_cast<std::uint32_t>(mesh.positions.size());
  for (const std::filesystem::path& targetPath : targets) {
    const ObjFile target = parseObj(targetPath, budget);
    if (target.positions.size() != base.positions.size()) {
      throw Error(targetPath.string() + ": has " + std::to_string(target.positions.size()) +
                  " vertices ('v' lines) but the base " + baseFile + " has " + std::to_string(base.positions.size()) +
                  "; a target must have the base's vertex count and order");
    }
    const std::vector<glm::vec3> smooth = computeSmoothNormals(target.positions, triangles);
    std::vector<glm::vec3> dp(vertexCount);
    std::vector<glm::vec3> dn(vertexCount);
    for (std::uint32_t r = 0; r < vertexCount; ++r) {
      const std::uint32_t v = prim.sourcePositions[r];
      dp[r] = target.positions[v] - base.positions[v];
      dn[r] = smooth[v] - baseSmooth[v];
    }
    SparseBuildOptions options;
    options.source = targetPath.string();
    const std::string name = targetPath.stem().string();
    mesh.targets.push_back(sparseTargetFromDeltas(name, vertexCount, dp, dn, options));
    prim.normalDeltasDerived.push_back(1);
    assetMesh.targetNames.push_back(name);
  }
  validate(mesh);
  assetMesh.defaultWeights.assign(targets.size(), 0.0f);
  assetMesh.primitives.push_back(std::move(prim));
  asset.meshes.push_back(std::move(assetMesh));
  AssetNode node;
  node.weights = asset.meshes[0].defaultWeights;
  asset.nodes.push_back(std::move(node));
  return asset;
}

MorphAsset loadObjTargetSet(const std::filesystem::path& base, const std::filesystem::path& directory,
                            const LoadOptions& options) {
  if (!std::filesystem::is_directory(directory)) throw Error(directory.string() + ": not a directory");
  std::vector<std::filesystem::path> targets;
  std::error_code ec;
  const auto baseCanonical = std::filesystem::weakly_canonical(base, ec);
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".obj") continue;
    if (std::filesystem::weakly_canonical(entry.path(), ec) == baseCanonical) continue;
    targets.push_back(entry.path());
  }
  std::sort(targets.begin(), targets.end());
  return loadObjTargetSet(base, std::span<const std::filesystem::path>(targets), options);
}

}  // namespace sparsemorph
