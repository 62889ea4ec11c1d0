#pragma once
// What morphbench measures: a mesh set (an asset file, or a procedural mesh) and the weights of
// every frame. Parsed from --asset / --procedural / --preset / --sweep.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include <sparsemorph/sparsemorph.h>

namespace morphbench {

struct ProceduralSpec {
  std::uint32_t vertices = 25000;
  std::uint32_t targets = 50;
  double density = 0.08;
  double densityMax = 0.0;  // density=LO-HI: each target's density in [LO, HI] (seeded)
  std::uint32_t active = 8;
  std::uint64_t seed = 1;
  std::optional<float> weight;  // every active target at this weight; else random in [-0.5, 1.5]
  std::uint32_t joints = 0;     // joints=J: skinned to a spine of J joints that bends every frame
};

// Parses "vertices=N,targets=T,density=D,active=K,seed=S,weight=W" (any subset, any order) over `into`.
// Throws sparsemorph::Error naming the bad key or value.
ProceduralSpec parseProcedural(const std::string& text, ProceduralSpec into = {});

// The workloads named in issue 5: face-14, face-50, crowd, large.
std::optional<ProceduralSpec> presetSpec(const std::string& name);
std::vector<std::string> presetNames();

struct AssetSpec {
  std::filesystem::path path;
  std::vector<std::filesystem::path> objTargets;
  sparsemorph::PoseRequest pose;        // --weight / --weight-index / --time / --animation
  std::optional<std::uint32_t> active;  // --active K: K random targets per mesh (seeded)
  std::optional<float> activeWeight;    // --active-weight W: at this weight, else random
  bool animate = false;                 // sample the animation at 30 fps, one step per frame
  bool unskinned = false;               // --unskinned: draw skinned meshes in their bind pose, unskinned
  std::uint64_t seed = 1;
  sparsemorph::DeltaEpsilon epsilon;    // --epsilon: deltas below it dropped at load
};

// One part drawn per frame: a mesh with its transform and material colour.
struct Part {
  const sparsemorph::MorphMesh* mesh = nullptr;
  glm::mat4 world{1.0f};
  glm::vec4 baseColor{0.8f, 0.78f, 0.75f, 1.0f};
  const sparsemorph::TextureImage* texture = nullptr;
  bool doubleSided = false;  // the material's; procedural spheres are closed and single-sided
  const sparsemorph::SkinWeights* skin = nullptr;  // skinned: drawn with posesAt()'s joint matrices
};

// Where every part is drawn in one frame: its world transform (the identity for skinned parts,
// whose joint matrices are in world space) and its joint matrices (empty when unskinned).
struct PartPoses {
  std::vector<glm::mat4> worlds;
  std::vector<std::vector<glm::mat4>> joints;
};

// A built workload: the meshes live here; weightsAt(frame) gives every part's weights.
class Workload {
 public:
  static std::unique_ptr<Workload> procedural(const std::string& name, const ProceduralSpec& spec);
  static std::unique_ptr<Workload> asset(const std::string& name, const AssetSpec& spec);

  const std::string& name() const { return name_; }
  const std::string& description() const { return description_; }
  const std::vector<Part>& parts() const { return parts_; }
  // --instances N: N copies of every part, each posed on its own (a crowd). An animated copy i
  // plays kInstancePhase * i frames ahead, so the copies are out of step; static poses repeat.
  void replicate(std::uint32_t instances);
  static constexpr std::uint32_t kInstancePhase = 7;
  // Per part, the weights of frame `frame` (0-based). Constant unless the workload animates.
  std::vector<std::vector<float>> weightsAt(std::uint32_t frame) const;
  // Per part, its transform and joints in frame `frame`: the animation's node channels at the
  // same time as the weights.
  PartPoses posesAt(std::uint32_t frame) const;
  bool skinned() const;
  bool animated() const { return animated_; }

  std::uint32_t vertices() const;
  std::uint32_t targets() const;
  // Active targets and the deltas they move, summed over parts, for the weights of `frame`.
  std::uint32_t activeTargets(std::uint32_t frame) const;
  std::uint64_t activeDeltas(std::uint32_t frame) const;
  double density() const;  // mean fraction of vertices a target moves

 private:
  std::string name_;
  std::string description_;
  std::vector<Part> parts_;
  std::vector<std::unique_ptr<sparsemorph::MorphMesh>> ownedMeshes_;
  std::unique_ptr<sparsemorph::SkinWeights> ownedSkin_;  // the procedural spine
  std::unique_ptr<sparsemorph::MorphAsset> asset_;
  std::vector<std::uint32_t> partNode_;  // asset node (or mesh) index per part
  std::function<std::vector<std::vector<float>>(std::uint32_t)> weights_;
  std::function<PartPoses(std::uint32_t)> poses_;  // empty: the parts' static worlds, no joints
  bool animated_ = false;
};

}  // namespace morphbench
