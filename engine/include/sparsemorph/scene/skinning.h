#pragma once
// Posing a glTF scene: node transforms at a time of an animation, the joint matrices of its
// skins, and linear blend skinning of morphed vertices (the glTF 2.0 specification, "Skins" and
// "Animations": the morph is applied first, then the skin).
//
// The CPU reference of the GPU paths and the way morphrender's --export-obj poses a character.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/morph/gpu_mesh.h"

namespace sparsemorph {

inline constexpr std::size_t kNoAnimation = std::numeric_limits<std::size_t>::max();

// A node track's value at `time`: xyz (and w for rotations, normalized). STEP takes the last key
// at or before the time; LINEAR interpolates (rotations by shortest-path slerp); CUBICSPLINE is
// the Hermite spline of the glTF spec's Appendix C. Clamped to the first and last key.
glm::vec4 sampleNodeTrack(const NodeTrack& track, float time);

// The world transform of every scene node (asset.sceneNodes order), with the node channels of
// `animation` sampled at `time` (kNoAnimation: the file's static transforms).
std::vector<glm::mat4> poseNodes(const MorphAsset& asset, std::size_t animation = kNoAnimation, float time = 0.0f);

// A skin's joint matrices in world space: world(joint j) * inverseBindMatrix j. glTF ignores the
// skinned mesh's own node transform, so skinned vertices land in world space.
std::vector<glm::mat4> skinMatrices(const MorphAsset& asset, std::size_t skin, std::span<const glm::mat4> nodeWorlds);

// Linear blend skinning in place: each vertex by the weighted sum of its joints' matrices, its
// normal by that sum's inverse transpose, renormalized. Throws Error when the influences do not
// cover the vertices or name a joint past `joints`.
void skinVertices(std::span<MorphVertex> vertices, const SkinWeights& skin, std::span<const glm::mat4> joints);
// Tangents (glTF TANGENT: xyz, handedness w) by the same blended matrices: xyz transformed and
// renormalized, w kept. Same errors as skinVertices.
void skinTangents(std::span<glm::vec4> tangents, const SkinWeights& skin, std::span<const glm::mat4> joints);

// Every primitive of a skinned drawn node (the first node that draws its mesh) skinned into
// world space; the others untouched (mesh-local). `pose` is per primitive in file order
// (evaluateAssetPose).
void skinAssetPose(const MorphAsset& asset, std::vector<std::vector<MorphVertex>>& pose,
                   std::span<const glm::mat4> nodeWorlds);

}  // namespace sparsemorph
