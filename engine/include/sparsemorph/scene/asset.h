#pragma once
// The asset data model: meshes with morph targets (one MorphMesh per glTF primitive), nodes,
// skins, weight and node animations, VRM expressions, decoded textures. What a loader fills
// (assets/load_asset.h) and a posed scene draws (scene/posed_scene.h).
//
// Layer `scene/` owns the data model, animation sampling, skinning on the host and posing a
// scene for the renderer. It uses `morph/`, `methods/` and `render/` (the core) and no file
// format: a scene can be built by hand and posed with the core's dependencies alone (Vulkan,
// GLM), in the library's scene part.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/morph/delta_pruning.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/morph/skin_weights.h"
#include "sparsemorph/render/image.h"

namespace sparsemorph {

struct AssetPrimitive {
  std::uint32_t mesh = 0;       // glTF mesh index
  std::uint32_t primitive = 0;  // index within the mesh
  MorphMesh geometry;           // name: "<file>: mesh M primitive P"; targets named as the mesh's
  bool normalsComputed = false; // the file had no normals: smooth normals were computed
  std::vector<std::uint8_t> normalDeltasDerived;  // per target: no NORMAL deltas in the file, derived
  // OBJ sets: the `v` line (0-based) each vertex comes from. Vertices split at uv seams share
  // one, and with it one morphed position. Empty for glTF.
  std::vector<std::uint32_t> sourcePositions;
  std::uint32_t sourcePositionCount = 0;
  glm::vec4 baseColor{0.8f, 0.78f, 0.75f, 1.0f};  // glTF material baseColorFactor (linear)
  int baseColorTexture = -1;  // index into MorphAsset::textures, sampled with TEXCOORD_0
  // glTF material doubleSided (false without a material, as the spec's default material). OBJ
  // sets are single-sided: OBJ faces wind counter-clockwise seen from outside.
  bool doubleSided = false;
  SkinWeights skin;  // JOINTS_n / WEIGHTS_n; empty for a primitive without them
};

struct AssetMesh {
  std::string name;
  std::vector<std::string> targetNames;  // mesh.extras.targetNames, else "target_<i>"
  std::vector<float> defaultWeights;     // mesh.weights, else zeros
  std::vector<AssetPrimitive> primitives;  // all share one weights array
};

// A glTF skin: the joints (node indices) and the matrices from mesh space to each joint's space
// in the bind pose.
struct AssetSkin {
  std::string name;
  std::vector<std::uint32_t> joints;
  std::vector<glm::mat4> inverseBindMatrices;  // one per joint; identity where the file gives none
  int skeleton = -1;                           // informative only (glTF: not used for skinning)
};

// Every glTF node, in file order, with its local transform: translation, rotation (unit
// quaternion, normalized at load) and scale, or a matrix (glTF never animates those).
struct SceneNode {
  std::string name;
  int parent = -1;
  std::vector<std::uint32_t> children;
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};
  bool hasMatrix = false;
  glm::mat4 matrix{1.0f};
  int mesh = -1;
  int skin = -1;
};

// A node of the scene that draws a mesh.
struct AssetNode {
  std::uint32_t node = 0;
  std::uint32_t mesh = 0;
  int skin = -1;                // index into MorphAsset::skins: the mesh is skinned, its node transform unused
  glm::mat4 world{1.0f};        // node transform times its parents'
  std::vector<float> weights;   // node.weights, else mesh.weights, else zeros
};

enum class Interpolation { Step, Linear, CubicSpline };

// One glTF animation channel whose path is "weights".
struct WeightTrack {
  std::uint32_t node = 0;
  std::uint32_t mesh = 0;
  std::uint32_t targetCount = 0;
  Interpolation interpolation = Interpolation::Linear;
  std::vector<float> times;   // strictly increasing
  // targetCount values per keyframe; CUBICSPLINE: per keyframe in-tangents, values, out-tangents
  std::vector<float> values;
};

enum class NodePath { Translation, Rotation, Scale };

// One glTF animation channel that moves a node: 3 components per value (4 for rotations, x y z w);
// CUBICSPLINE: per keyframe the in-tangent, the value and the out-tangent.
struct NodeTrack {
  std::uint32_t node = 0;
  NodePath path = NodePath::Translation;
  Interpolation interpolation = Interpolation::Linear;
  std::vector<float> times;  // strictly increasing
  std::vector<float> values;
};

// A glTF animation: its weight channels and its node channels. start and end span both.
struct WeightAnimation {
  std::string name;
  std::vector<WeightTrack> tracks;
  std::vector<NodeTrack> nodeTracks;
  float start = 0.0f;
  float end = 0.0f;
};

// A named set of (target, weight) binds posed as one: VRM 1.0 `VRMC_vrm.expressions` (preset and
// custom) and VRM 0.x `blendShapeMaster.blendShapeGroups` (whose 0-100 weights are scaled to 0-1).
// Posing an expression at v adds v * weight to each bound target.
struct AssetExpression {
  struct Bind {
    std::uint32_t mesh = 0;
    std::uint32_t target = 0;
    float weight = 1.0f;
  };
  std::string name;
  std::vector<Bind> binds;
};

struct MorphAsset {
  std::string source;  // the file
  std::vector<AssetMesh> meshes;
  std::vector<AssetNode> nodes;
  std::vector<WeightAnimation> animations;
  std::vector<TextureImage> textures;  // one per glTF texture
  std::vector<SceneNode> sceneNodes;    // every node (glTF); empty for OBJ sets
  std::vector<std::uint32_t> sceneRoots;  // the shown scene's root nodes
  std::vector<AssetSkin> skins;
  std::vector<AssetExpression> expressions;  // VRM avatars
  std::vector<std::string> warnings;  // what was skipped (points and lines), each naming the file and the object
  // The way the model faces: +Z by glTF 2.0's convention, -Z for a VRM 0.x avatar (VRM 0.x
  // specification, "the model faces -Z"; VRM 1.0 returned to +Z). Cameras measure yaw from it.
  glm::vec3 front{0.0f, 0.0f, 1.0f};

  std::size_t primitiveCount() const;
};

// A node's local transform: its matrix, or translation * rotation * scale (glTF 2.0, "Transformations").
glm::mat4 localTransform(const SceneNode& node);

// The nodes that draw the asset: its nodes, or for an asset without nodes one untransformed node
// per mesh.
std::vector<AssetNode> drawnNodes(const MorphAsset& asset);

// pruneSmallDeltas (morph/delta_pruning.h) on every primitive; each primitive's bounding box
// sets its own epsilon when it is relative. The report sums the counts and keeps the worst errors.
PruneReport pruneSmallDeltas(MorphAsset& asset, const DeltaEpsilon& epsilon);

// The weights of one track at time t (clamped to the keyframe range). The track must pass
// checkTrack (the loaders' tracks do); a value count that does not fit its keys throws Error.
std::vector<float> sampleWeights(const WeightTrack& track, float time);

// What sampling relies on, for tracks built by hand: finite, strictly increasing times, and
// exactly (targets or components) x keys values (x 3 for CUBICSPLINE), all finite. Throws Error
// naming `where` and the first problem.
void checkTrack(const WeightTrack& track, const std::string& where);
void checkTrack(const NodeTrack& track, const std::string& where);

// Weights of every AssetNode (same order as asset.nodes) at time t of one animation: animated
// nodes take the sampled values, the others their default weights.
std::vector<std::vector<float>> sampleAnimation(const MorphAsset& asset, std::size_t animation, float time);

}  // namespace sparsemorph
