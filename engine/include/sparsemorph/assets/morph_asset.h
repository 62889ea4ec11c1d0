#pragma once
// Assets with morph targets: glTF 2.0 (.gltf, .glb) and OBJ target sets, loaded into MorphMeshes
// (one per glTF primitive), with their nodes, default weights and weight animations.
//
// Layer `assets/` owns reading files from strangers (every accessor bounds-checked), animation
// sampling and derived normals, and writing baked poses (pose_obj.h). It uses `morph/` only.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/morph/delta_pruning.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

// A decoded base-colour texture: sRGB RGBA8, row 0 at the top. A texture that could not be read
// keeps `error` (naming the file and the image) instead of failing the load: geometry tools do
// not need it, and the renderer reports the error when it does.
struct TextureImage {
  std::string source;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> rgba;
  std::string error;
};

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
};

struct AssetMesh {
  std::string name;
  std::vector<std::string> targetNames;  // mesh.extras.targetNames, else "target_<i>"
  std::vector<float> defaultWeights;     // mesh.weights, else zeros
  std::vector<AssetPrimitive> primitives;  // all share one weights array
};

// A node of the scene that draws a mesh.
struct AssetNode {
  std::uint32_t node = 0;
  std::uint32_t mesh = 0;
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

struct WeightAnimation {
  std::string name;
  std::vector<WeightTrack> tracks;
  float start = 0.0f;
  float end = 0.0f;
};

struct MorphAsset {
  std::string source;  // the file
  std::vector<AssetMesh> meshes;
  std::vector<AssetNode> nodes;
  std::vector<WeightAnimation> animations;
  std::vector<TextureImage> textures;  // one per glTF texture

  std::size_t primitiveCount() const;
};

// Loads .gltf or .glb (by content: binary glTF starts with "glTF"). Throws Error naming the file
// and the offending object, e.g. "f.gltf: accessor 12 (mesh 0 primitive 1 target 3 NORMAL): ...".
MorphAsset loadGltf(const std::filesystem::path& path);

// An OBJ target set: a base OBJ plus one OBJ per target (the target's name is its file stem).
// Every target must have exactly the base's `v` lines in the same order: anything else is an
// error naming the file, the expected and the found count. Faces may be polygons (fan-
// triangulated). Normals are computed (smooth, per `v`) for the base where it has none and for
// every target; the difference of the computed normals is the normal delta.
MorphAsset loadObjTargetSet(const std::filesystem::path& base, std::span<const std::filesystem::path> targets);
// Every other .obj file in `directory`, in name order, is a target.
MorphAsset loadObjTargetSet(const std::filesystem::path& base, const std::filesystem::path& directory);

// The nodes that draw the asset: its nodes, or for an asset without nodes one untransformed node
// per mesh.
std::vector<AssetNode> drawnNodes(const MorphAsset& asset);

// Picks the loader by extension: .gltf / .glb, or .obj (then `targets` are its OBJ targets, or a
// single directory of them).
MorphAsset loadAsset(const std::filesystem::path& path, std::span<const std::filesystem::path> objTargets = {});

// pruneSmallDeltas (morph/delta_pruning.h) on every primitive; each primitive's bounding box
// sets its own epsilon when it is relative. The report sums the counts and keeps the worst errors.
PruneReport pruneSmallDeltas(MorphAsset& asset, const DeltaEpsilon& epsilon);

// The weights of one track at time t (clamped to the keyframe range).
std::vector<float> sampleWeights(const WeightTrack& track, float time);

// Weights of every AssetNode (same order as asset.nodes) at time t of one animation: animated
// nodes take the sampled values, the others their default weights.
std::vector<std::vector<float>> sampleAnimation(const MorphAsset& asset, std::size_t animation, float time);

// Smooth area-weighted vertex normals. Vertices at bit-identical positions are welded for the
// average, so seams split for uvs stay smooth. Triangles come from `indices`, or from consecutive
// vertex triples when it is empty. Vertices on no triangle get (0, 0, 1).
std::vector<glm::vec3> computeSmoothNormals(std::span<const glm::vec3> positions,
                                            std::span<const std::uint32_t> indices);

}  // namespace sparsemorph
