#include "fuzz_entries.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <sparsemorph/sparsemorph.h>

#include "morph/delta_encoding.h"  // internal: the GPU record encoding, checked on the host

namespace sparsemorph::fuzz {
namespace {

// A directory of this process for the files the loaders read; removed at exit.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    path = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("sparsemorph-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::filesystem::path write(const std::string& name, const char* data, std::size_t size) const {
    const auto file = path / name;
    std::ofstream(file, std::ios::binary | std::ios::trunc).write(data, static_cast<std::streamsize>(size));
    return file;
  }
};

const ScratchDir& scratch() {
  static const ScratchDir dir;
  return dir;
}

// The loaders' promises about what they return: every mesh valid, every skin and track usable.
bool assetHolds(const MorphAsset& asset) {
  for (const AssetMesh& mesh : asset.meshes) {
    for (const AssetPrimitive& p : mesh.primitives) {
      try {
        validate(p.geometry);
        if (!p.skin.empty()) checkSkinCoverage(p.skin, p.geometry.vertexCount(), "fuzz");
      } catch (const Error& e) {
        std::fprintf(stderr, "accepted an invalid primitive: %s\n", e.what());
        return false;
      }
    }
  }
  for (const AssetNode& node : asset.nodes) {
    if (node.mesh >= asset.meshes.size()) return false;
    if (node.skin < 0) continue;
    if (static_cast<std::size_t>(node.skin) >= asset.skins.size()) return false;
    for (const AssetPrimitive& p : asset.meshes[node.mesh].primitives) {
      if (!p.skin.empty() && p.skin.maxJoint >= asset.skins[static_cast<std::size_t>(node.skin)].joints.size()) return false;
    }
  }
  for (std::size_t a = 0; a < asset.animations.size(); ++a) {
    const WeightAnimation& anim = asset.animations[a];
    try {
      for (const WeightTrack& t : anim.tracks) checkTrack(t, "fuzz");
      for (const NodeTrack& t : anim.nodeTracks) checkTrack(t, "fuzz");
    } catch (const Error& e) {
      std::fprintf(stderr, "accepted an unusable track: %s\n", e.what());
      return false;
    }
    for (const float t : {anim.start, 0.5f * (anim.start + anim.end), anim.end, std::nanf("")}) {
      sampleAnimation(asset, a, t);
      if (!asset.sceneNodes.empty()) poseNodes(asset, a, t);
    }
  }
  for (const AssetExpression& e : asset.expressions) {
    for (const AssetExpression::Bind& b : e.binds) {
      if (b.mesh >= asset.meshes.size() || b.target >= asset.meshes[b.mesh].targetNames.size()) return false;
    }
  }
  return true;
}

// Little-endian values from the front of the input; zeros once it runs out.
class Reader {
 public:
  explicit Reader(Bytes b) : bytes_(b) {}
  template <typename T>
  T next() {
    T v{};
    const std::size_t n = std::min(sizeof v, bytes_.size() - at_);
    std::memcpy(&v, bytes_.data() + at_, n);
    at_ += n;
    return v;
  }
  float nextFloat() { return next<float>(); }
  glm::vec3 nextVec3() { return {nextFloat(), nextFloat(), nextFloat()}; }
  bool empty() const { return at_ >= bytes_.size(); }

 private:
  Bytes bytes_;
  std::size_t at_ = 0;
};

}  // namespace

bool gltf(Bytes input) {
  const bool binary = input.size() >= 4 && std::memcmp(input.data(), "glTF", 4) == 0;
  const auto file = scratch().write(binary ? "fuzz.glb" : "fuzz.gltf", reinterpret_cast<const char*>(input.data()), input.size());
  try {
    return assetHolds(loadGltf(file));
  } catch (const Error&) {
    return true;
  }
}

bool objSet(Bytes input) {
  const std::string text(reinterpret_cast<const char*>(input.data()), input.size());
  std::vector<std::string> parts;
  std::size_t from = 0;
  while (parts.size() < 8) {
    const std::size_t split = text.find("\n#target\n", from);
    parts.push_back(text.substr(from, split == std::string::npos ? std::string::npos : split - from));
    if (split == std::string::npos) break;
    from = split + 9;
  }
  const auto base = scratch().write("base.obj", parts[0].data(), parts[0].size());
  std::vector<std::filesystem::path> targets;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    targets.push_back(scratch().write("target" + std::to_string(i) + ".obj", parts[i].data(), parts[i].size()));
  }
  try {
    return assetHolds(loadObjTargetSet(base, targets));
  } catch (const Error&) {
    return true;
  }
}

bool sparse(Bytes input) {
  Reader r(input);
  MorphMesh mesh;
  mesh.name = "fuzz";
  const std::uint32_t vertices = r.next<std::uint16_t>() % 4096;
  const std::uint32_t targets = r.next<std::uint8_t>() % 12;
  const std::uint8_t flags = r.next<std::uint8_t>();
  for (std::uint32_t v = 0; v < vertices && !r.empty(); ++v) {
    mesh.positions.push_back(r.nextVec3());
    mesh.normals.push_back(r.nextVec3());
  }
  if (flags & 1) mesh.normals.resize(mesh.normals.size() / 2);  // counts that differ
  if (flags & 2) mesh.tangents.assign(mesh.positions.size(), glm::vec4(1, 0, 0, (flags & 4) ? 1.0f : 0.5f));
  if (flags & 8) {
    const std::uint32_t count = r.next<std::uint16_t>() % 600;
    for (std::uint32_t i = 0; i < count; ++i) mesh.indices.push_back(r.next<std::uint32_t>() % (vertices + 2));
  }
  for (std::uint32_t t = 0; t < targets; ++t) {
    MorphTarget target;
    target.name = "t" + std::to_string(t);
    const std::uint32_t deltas = r.next<std::uint16_t>() % 512;
    for (std::uint32_t d = 0; d < deltas && !r.empty(); ++d) {
      SparseDelta delta;
      delta.vertex = (flags & 16) ? r.next<std::uint32_t>() : r.next<std::uint16_t>();
      delta.position = r.nextVec3();
      delta.normal = r.nextVec3();
      if (!mesh.tangents.empty()) delta.tangent = r.nextVec3();
      target.deltas.push_back(delta);
    }
    mesh.targets.push_back(std::move(target));
  }
  std::vector<float> weights;
  for (std::uint32_t t = 0; t < targets; ++t) weights.push_back(r.nextFloat());
  try {
    validate(mesh);
  } catch (const Error&) {
    // Sorted, de-duplicated and in range, a dense build of the same values must go through the
    // builder's own checks without crashing.
    if (mesh.positions.empty()) return true;
    std::vector<glm::vec3> dense(mesh.positions.size(), glm::vec3(0.0f));
    for (const MorphTarget& t : mesh.targets) {
      for (const SparseDelta& d : t.deltas) {
        if (d.vertex < dense.size()) dense[d.vertex] = d.position;
      }
    }
    try {
      sparseTargetFromDeltas("dense", mesh.vertexCount(), dense, {});
    } catch (const Error&) {
    }
    return true;
  }
  // A valid mesh: every host consumer takes it.
  try {
    detail::encodeDeltas(mesh, (flags & 32) ? 4096 : (1u << 27), 8);
  } catch (const Error&) {  // more segments than a batch binds: a named error
  }
  try {
    validateWeights(mesh, weights, "fuzz");
  } catch (const Error&) {
    return true;
  }
  const ReferencePose pose = evaluateReference(mesh, weights);
  for (const glm::dvec3& p : pose.positions) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      std::fprintf(stderr, "a valid mesh and valid weights gave a non-finite position\n");
      return false;
    }
  }
  precisionBound(mesh, weights);
  return true;
}

bool animation(Bytes input) {
  Reader r(input);
  const std::uint8_t kind = r.next<std::uint8_t>();
  const auto interpolation = static_cast<Interpolation>(r.next<std::uint8_t>() % 3);
  const std::uint32_t keys = r.next<std::uint8_t>() % 64;
  std::vector<float> times;
  for (std::uint32_t k = 0; k < keys; ++k) times.push_back(r.nextFloat());
  std::vector<float> values;
  while (!r.empty() && values.size() < 64 * 3 * 16) values.push_back(r.nextFloat());
  std::vector<float> probes = {std::nanf(""), -INFINITY, INFINITY, 0.0f};
  for (const float t : times) probes.insert(probes.end(), {t, std::nextafter(t, INFINITY), std::nextafter(t, -INFINITY)});
  try {
    if (kind & 1) {
      NodeTrack track{0, static_cast<NodePath>((kind >> 1) % 3), interpolation, times, values};
      const std::size_t perKey = (track.path == NodePath::Rotation ? 4u : 3u) * (interpolation == Interpolation::CubicSpline ? 3u : 1u);
      if (kind & 8) track.values.resize(perKey * keys);  // the right count, often
      checkTrack(track, "fuzz");
      for (const float t : probes) sampleNodeTrack(track, t);
    } else {
      WeightTrack track{0, 0, (kind >> 1) % 16u, interpolation, times, values};
      const std::size_t perKey = track.targetCount * (interpolation == Interpolation::CubicSpline ? 3u : 1u);
      if (kind & 64) track.values.resize(perKey * keys);
      checkTrack(track, "fuzz");
      for (const float t : probes) {
        if (sampleWeights(track, t).size() != track.targetCount) return false;
      }
    }
  } catch (const Error&) {
  }
  return true;
}

Entry entryNamed(std::string_view name) {
  if (name == "gltf" || name == "glb") return gltf;
  if (name == "obj") return objSet;
  if (name == "sparse") return sparse;
  if (name == "animation") return animation;
  return nullptr;
}

}  // namespace sparsemorph::fuzz
