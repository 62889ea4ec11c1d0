#include "workload.h"

#include "procedural_skin.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace morphbench {

using sparsemorph::Error;

namespace {

template <typename T>
T parseValue(const std::string& key, const std::string& value) {
  char* end = nullptr;
  if constexpr (std::is_floating_point_v<T>) {
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !std::isfinite(v)) {
      throw Error("--procedural: " + key + "=" + value + " is not a number");
    }
    return static_cast<T>(v);
  } else {
    const long long v = std::strtoll(value.c_str(), &end, 10);
    if (end == value.c_str() || *end != '\0' || v < 0) {
      throw Error("--procedural: " + key + "=" + value + " is not a non-negative integer");
    }
    return static_cast<T>(v);
  }
}

}  // namespace

// The keys of --procedural, as --help lists them.
constexpr const char* kProceduralKeys = "vertices, targets, density, active, seed, weight, joints";

ProceduralSpec parseProcedural(const std::string& text, ProceduralSpec spec) {
  std::stringstream in(text);
  std::string item;
  bool activeGiven = false;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error("--procedural: '" + item + "' is not KEY=VALUE (" + kProceduralKeys + ")");
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (key == "vertices") {
      spec.vertices = parseValue<std::uint32_t>(key, value);
    } else if (key == "targets") {
      spec.targets = parseValue<std::uint32_t>(key, value);
    } else if (key == "density") {
      const auto dash = value.find('-', 1);  // LO-HI: a range per target
      spec.density = parseValue<double>(key, value.substr(0, dash));
      spec.densityMax = dash == std::string::npos ? 0.0 : parseValue<double>(key, value.substr(dash + 1));
    } else if (key == "active") {
      spec.active = parseValue<std::uint32_t>(key, value);
      activeGiven = true;
    } else if (key == "seed") {
      spec.seed = parseValue<std::uint64_t>(key, value);
    } else if (key == "joints") {
      spec.joints = parseValue<std::uint32_t>(key, value);
      if (spec.joints == 1 || spec.joints > 256) throw Error("--procedural: joints=" + value + " must be 0 (unskinned) or 2..256");
    } else if (key == "weight") {
      const float w = parseValue<float>(key, value);
      if (w == 0.0f || std::fabs(w) > sparsemorph::MeshLimits::maxAbsWeight) {
        throw Error("--procedural: weight=" + value + " must be nonzero and at most 1e6 in magnitude (active=0 for none)");
      }
      spec.weight = w;
    } else {
      throw Error("--procedural: unknown key '" + key + "' (" + kProceduralKeys + ")");
    }
  }
  if (spec.vertices < 3 || spec.vertices > sparsemorph::MeshLimits::maxVertices) {
    throw Error("--procedural: vertices=" + std::to_string(spec.vertices) + " is out of range (3 to " +
                std::to_string(sparsemorph::MeshLimits::maxVertices) + ")");
  }
  if (spec.targets > sparsemorph::MeshLimits::maxTargets) {
    throw Error("--procedural: targets=" + std::to_string(spec.targets) + " is past the limit of " +
                std::to_string(sparsemorph::MeshLimits::maxTargets));
  }
  if (!(spec.density > 0.0 && spec.density <= 1.0)) {
    std::ostringstream d;
    d << spec.density;
    throw Error("--procedural: density=" + d.str() + " is not in (0, 1]");
  }
  if (spec.densityMax != 0.0 && !(spec.densityMax > spec.density && spec.densityMax <= 1.0)) {
    throw Error("--procedural: density=LO-HI needs LO < HI <= 1");
  }
  if (!activeGiven) spec.active = std::min(spec.active, spec.targets);  // the base spec's, where it has fewer targets
  if (spec.active > spec.targets) {
    throw Error("--procedural: active=" + std::to_string(spec.active) +
                " is more than targets=" + std::to_string(spec.targets));
  }
  const double deltas = std::round(std::max(spec.density, spec.densityMax) * spec.vertices) * spec.targets;
  if (deltas > static_cast<double>(sparsemorph::MeshLimits::maxTotalDeltas)) {
    throw Error("--procedural: " + std::to_string(static_cast<unsigned long long>(deltas)) +
                " deltas are past the limit of " + std::to_string(sparsemorph::MeshLimits::maxTotalDeltas));
  }
  return spec;
}

std::optional<ProceduralSpec> presetSpec(const std::string& name) {
  // Issue 5's workloads: a face whose 14 targets all fit dense-attribute's slots, a face with 50,
  // a crowd-scale mesh, and a large one whose deltas need several storage-buffer bindings.
  if (name == "face-14") return ProceduralSpec{25000, 14, 0.08, 0.0, 4, 1};
  if (name == "face-50") return ProceduralSpec{25000, 50, 0.08, 0.0, 8, 1};
  if (name == "crowd") return ProceduralSpec{250000, 256, 0.02, 0.0, 16, 1};
  // An ARKit-sized face: 52 targets on 2,700 vertices (ARKit's face mesh has 1,220), 8% each, 8 active.
  if (name == "arkit") return ProceduralSpec{2700, 52, 0.08, 0.0, 8, 1};
  if (name == "large") return ProceduralSpec{1000000, 1000, 0.01, 0.0, 64, 1};
  // A dense scan face (photogrammetry or sculpted blend shapes): 29k vertices, 57 targets that
  // each move 20-60% of the mesh, 8 active.
  if (name == "scan") return ProceduralSpec{29000, 57, 0.2, 0.6, 8, 1};
  // A character: a face-sized mesh with ARKit's 52 targets, skinned to a 16-joint spine that
  // bends every frame (morph, then skin, as engines do).
  if (name == "character") return ProceduralSpec{25000, 52, 0.04, 0.0, 8, 1, std::nullopt, 16};
  return std::nullopt;
}

std::vector<std::string> presetNames() { return {"face-14", "face-50", "arkit", "scan", "crowd", "large", "character"}; }

std::unique_ptr<Workload> Workload::procedural(const std::string& name, const ProceduralSpec& spec) {
  auto w = std::make_unique<Workload>();
  w->name_ = name;
  std::ostringstream d;
  d << "procedural vertices=" << spec.vertices << ",targets=" << spec.targets << ",density=" << spec.density;
  if (spec.densityMax > 0.0) d << "-" << spec.densityMax;
  d << ",active=" << spec.active << ",seed=" << spec.seed;
  if (spec.joints > 0) d << ",joints=" << spec.joints;
  w->description_ = d.str();
  sparsemorph::ProceduralParams params;
  params.vertices = spec.vertices;
  params.targets = spec.targets;
  params.density = spec.density;
  params.densityMax = spec.densityMax;
  params.seed = spec.seed;
  w->ownedMeshes_.push_back(std::make_unique<sparsemorph::MorphMesh>(sparsemorph::makeProceduralMesh(params)));
  w->parts_.push_back({w->ownedMeshes_.back().get()});
  if (spec.joints > 0) {
    const sparsemorph::MorphMesh* mesh = w->ownedMeshes_.back().get();
    w->ownedSkin_ = std::make_unique<sparsemorph::SkinWeights>(makeSpineSkin(*mesh, spec.joints));
    w->parts_.back().skin = w->ownedSkin_.get();
    w->animated_ = true;
    w->poses_ = [mesh, joints = spec.joints](std::uint32_t frame) {
      return PartPoses{{glm::mat4(1.0f)}, {spineJoints(*mesh, joints, static_cast<float>(frame) / 30.0f)}};
    };
  }
  const std::vector<float> weights =
      spec.weight ? sparsemorph::makeRandomWeights(spec.targets, spec.active, spec.seed + 1, *spec.weight, *spec.weight)
                  : sparsemorph::makeRandomWeights(spec.targets, spec.active, spec.seed + 1);
  w->weights_ = [weights](std::uint32_t) { return std::vector<std::vector<float>>{weights}; };
  return w;
}

namespace {

// The parts (one per drawn node and primitive, in order) placed by the scene's node transforms.
PartPoses partPoses(const sparsemorph::MorphAsset& asset, const std::vector<Part>& parts,
                    const std::vector<sparsemorph::AssetNode>& nodes, const std::vector<glm::mat4>& worlds) {
  PartPoses out;
  std::size_t p = 0;
  for (const sparsemorph::AssetNode& node : nodes) {
    std::vector<glm::mat4> joints;
    if (node.skin >= 0) joints = sparsemorph::skinMatrices(asset, static_cast<std::size_t>(node.skin), worlds);
    for (std::size_t k = 0; k < asset.meshes.at(node.mesh).primitives.size(); ++k, ++p) {
      const bool skinned = parts.at(p).skin != nullptr;
      out.worlds.push_back(skinned ? glm::mat4(1.0f) : node.node < worlds.size() ? worlds[node.node] : node.world);
      out.joints.push_back(skinned ? joints : std::vector<glm::mat4>());
    }
  }
  return out;
}

// --active K: K random targets per mesh, seeded (the same pose on every run), per part.
std::function<std::vector<std::vector<float>>(std::uint32_t)> randomActiveWeights(const sparsemorph::MorphAsset& asset,
                                                                                 const AssetSpec& spec,
                                                                                 const std::vector<std::uint32_t>& partMesh) {
  std::vector<std::vector<float>> random;
  for (std::uint32_t m = 0; m < asset.meshes.size(); ++m) {
    const auto count = static_cast<std::uint32_t>(asset.meshes[m].targetNames.size());
    const std::uint32_t k = std::min(*spec.active, count);
    random.push_back(spec.activeWeight
                         ? sparsemorph::makeRandomWeights(count, k, spec.seed + 1 + m, *spec.activeWeight, *spec.activeWeight)
                         : sparsemorph::makeRandomWeights(count, k, spec.seed + 1 + m));
  }
  return [random, partMesh](std::uint32_t) {
    std::vector<std::vector<float>> out;
    for (std::uint32_t m : partMesh) out.push_back(random[m]);
    return out;
  };
}

// Nothing to measure is a bad request, not a row of ratios of noise.
void refuseNothingToMeasure(const AssetSpec& spec, const sparsemorph::MorphAsset& asset, const std::vector<Part>& parts) {
  std::size_t targets = 0;
  for (const Part& part : parts) targets += part.mesh->targetCount();
  if (targets == 0) throw sparsemorph::RequestError(spec.path.string() + ": the asset has no morph targets: nothing to measure");
  if (spec.animate && !spec.active && asset.animations.empty()) {
    throw sparsemorph::RequestError(spec.path.string() + ": --animate: the asset has no animation (pose it with --weight, "
                                    "--active or --time instead)");
  }
}

}  // namespace

std::unique_ptr<Workload> Workload::asset(const std::string& name, const AssetSpec& spec) {
  auto w = std::make_unique<Workload>();
  w->name_ = name;
  w->asset_ = std::make_unique<sparsemorph::MorphAsset>(sparsemorph::loadAsset(spec.path, spec.objTargets));
  std::string pruned;
  if (spec.epsilon.value > 0.0) pruned = ", " + describePrune(pruneSmallDeltas(*w->asset_, spec.epsilon));
  const sparsemorph::MorphAsset& asset = *w->asset_;
  const bool hasNodes = !asset.nodes.empty();
  const std::vector<sparsemorph::AssetNode> nodes = sparsemorph::drawnNodes(asset);
  for (std::uint32_t n = 0; n < nodes.size(); ++n) {
    const sparsemorph::AssetMesh& mesh = asset.meshes.at(nodes[n].mesh);
    for (const sparsemorph::AssetPrimitive& prim : mesh.primitives) {
      const int texture = prim.baseColorTexture;
      const bool skinned = nodes[n].skin >= 0 && !prim.skin.empty() && !spec.unskinned;
      w->parts_.push_back({&prim.geometry, nodes[n].world, prim.baseColor,
                           texture >= 0 ? &asset.textures.at(static_cast<std::size_t>(texture)) : nullptr,
                           prim.doubleSided, skinned ? &prim.skin : nullptr});
      w->partNode_.push_back(n);
    }
  }
  if (w->parts_.empty()) throw Error(spec.path.string() + ": the asset has no primitives to morph");
  refuseNothingToMeasure(spec, asset, w->parts_);
  std::vector<std::uint32_t> partMesh;
  for (std::uint32_t n : w->partNode_) partMesh.push_back(nodes[n].mesh);

  const std::vector<std::vector<float>> meshWeights = sparsemorph::resolveMeshWeights(asset, spec.pose);
  std::string pose = "weights from the file and --weight";
  if (spec.active) {
    pose = "active=" + std::to_string(*spec.active) + " random targets (seed " + std::to_string(spec.seed) + ") at " +
           (spec.activeWeight ? "weight " + (std::ostringstream() << *spec.activeWeight).str() : std::string("random weights"));
    w->weights_ = randomActiveWeights(asset, spec, partMesh);
    // The nodes (and a skinned part's joints) as the file and --time place them.
    const PartPoses fixed = partPoses(asset, w->parts_, nodes, sparsemorph::resolveNodeWorlds(asset, spec.pose));
    w->poses_ = [fixed](std::uint32_t) { return fixed; };
  } else if (spec.animate && !asset.animations.empty()) {
    std::size_t animation = 0;
    for (std::size_t a = 0; a < asset.animations.size(); ++a) {
      if (asset.animations[a].name == spec.pose.animation) animation = a;
    }
    const sparsemorph::MorphAsset* source = w->asset_.get();
    const auto partNode = w->partNode_;
    const float start = spec.pose.time.value_or(0.0f);
    const sparsemorph::WeightAnimation& anim = asset.animations[animation];
    const float first = anim.start;
    const float length = anim.end - anim.start;
    w->animated_ = hasNodes;
    pose = "animation '" + anim.name + "' looped at 30 frames per second";
    // Looped, as a game plays it: past the last keyframe the time wraps to the first. Weights
    // and node transforms sample the same time.
    const auto timeOf = [start, first, length](std::uint32_t frame) {
      float t = start + static_cast<float>(frame) / 30.0f;
      if (length > 0.0f) t = first + std::fmod(std::max(t - first, 0.0f), length);
      return t;
    };
    w->poses_ = [source, animation, timeOf, parts = w->parts_, nodes](std::uint32_t frame) {
      return partPoses(*source, parts, nodes, sparsemorph::poseNodes(*source, animation, timeOf(frame)));
    };
    w->weights_ = [source, animation, partNode, partMesh, meshWeights, timeOf, hasNodes](std::uint32_t frame) {
      std::vector<std::vector<float>> out;
      if (!hasNodes) {
        for (std::uint32_t m : partMesh) out.push_back(meshWeights[m]);
        return out;
      }
      const auto nodeWeights = sparsemorph::sampleAnimation(*source, animation, timeOf(frame));
      for (std::uint32_t n : partNode) out.push_back(nodeWeights[n]);
      return out;
    };
  } else {
    if (spec.pose.time) pose = "animation at t=" + std::to_string(*spec.pose.time) + " s and --weight";
    const PartPoses fixed = partPoses(asset, w->parts_, nodes, sparsemorph::resolveNodeWorlds(asset, spec.pose));
    w->poses_ = [fixed](std::uint32_t) { return fixed; };
    w->weights_ = [meshWeights, partMesh](std::uint32_t) {
      std::vector<std::vector<float>> out;
      for (std::uint32_t m : partMesh) out.push_back(meshWeights[m]);
      return out;
    };
  }
  w->description_ = spec.path.filename().string() + ", " + pose + pruned;
  return w;
}

std::vector<std::vector<float>> Workload::weightsAt(std::uint32_t frame) const { return weights_(frame); }

PartPoses Workload::posesAt(std::uint32_t frame) const {
  if (poses_) return poses_(frame);
  PartPoses out;
  for (const Part& part : parts_) {
    out.worlds.push_back(part.world);
    out.joints.emplace_back();
  }
  return out;
}

bool Workload::skinned() const {
  for (const Part& part : parts_) if (part.skin) return true;
  return false;
}

void Workload::replicate(std::uint32_t instances) {
  if (instances <= 1) return;
  const std::vector<Part> one = parts_;
  parts_.clear();
  for (std::uint32_t i = 0; i < instances; ++i) parts_.insert(parts_.end(), one.begin(), one.end());
  const auto single = weights_;
  const bool animated = animated_;
  if (poses_) {
    const auto singlePoses = poses_;
    poses_ = [singlePoses, instances, animated](std::uint32_t frame) {
      PartPoses all;
      for (std::uint32_t i = 0; i < instances; ++i) {
        PartPoses posed = singlePoses(animated ? frame + kInstancePhase * i : frame);
        all.worlds.insert(all.worlds.end(), posed.worlds.begin(), posed.worlds.end());
        all.joints.insert(all.joints.end(), std::make_move_iterator(posed.joints.begin()),
                          std::make_move_iterator(posed.joints.end()));
      }
      return all;
    };
  }
  weights_ = [single, instances, animated](std::uint32_t frame) {
    std::vector<std::vector<float>> all;
    for (std::uint32_t i = 0; i < instances; ++i) {
      auto w = single(animated ? frame + kInstancePhase * i : frame);
      all.insert(all.end(), std::make_move_iterator(w.begin()), std::make_move_iterator(w.end()));
    }
    return all;
  };
  description_ += ", " + std::to_string(instances) + " instances";
}

std::uint32_t Workload::vertices() const {
  std::uint32_t v = 0;
  for (const Part& p : parts_) v += p.mesh->vertexCount();
  return v;
}

std::uint32_t Workload::targets() const {
  std::uint32_t t = 0;
  for (const Part& p : parts_) t += p.mesh->targetCount();
  return t;
}

std::uint32_t Workload::activeTargets(std::uint32_t frame) const {
  const auto weights = weightsAt(frame);
  std::uint32_t n = 0;
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    for (std::size_t t = 0; t < weights[p].size(); ++t)
      n += weights[p][t] != 0.0f && !parts_[p].mesh->targets[t].deltas.empty();
  }
  return n;
}

std::uint64_t Workload::activeDeltas(std::uint32_t frame) const {
  const auto weights = weightsAt(frame);
  std::uint64_t n = 0;
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    for (std::size_t t = 0; t < weights[p].size(); ++t) {
      if (weights[p][t] != 0.0f) n += parts_[p].mesh->targets[t].deltas.size();
    }
  }
  return n;
}

double Workload::density() const {
  double sum = 0.0;
  std::size_t count = 0;
  for (const Part& p : parts_) {
    for (const auto& t : p.mesh->targets) {
      sum += static_cast<double>(t.deltas.size()) / std::max<std::uint32_t>(p.mesh->vertexCount(), 1);
      ++count;
    }
  }
  return count ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace morphbench
