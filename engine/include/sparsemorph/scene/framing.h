#pragma once
// What a camera frames when it draws an asset: by default the asset at rest (for an animated
// request, every pose of its animation), so that only the mesh moves from one pose to the next and
// the image's scale says nothing about the weights; or each pose's own bounds; or one node or mesh
// of it; or a point. A dataset whose framing followed the pose would teach a model that an open jaw
// makes a smaller head.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/scene/posed_scene.h"

namespace sparsemorph {

enum class FrameMode {
  Rest,  // the file's own weights and node transforms; with a time, its animation's whole span
  Pose,  // the pose drawn: the camera moves with the weights
};

struct Framing {
  FrameMode mode = FrameMode::Rest;
  std::string lookAt;              // a node or mesh name: frame only its primitives
  std::optional<glm::vec3> point;  // aim here (world space), at the distance the bounds ask for
};

// "rest" or "pose" (as --frame takes them); nullopt for anything else.
std::optional<FrameMode> frameModeNamed(const std::string& name);

// World-space bounds of the drawn primitives posed with these weights (resolveMeshWeights) and
// node worlds (resolveNodeWorlds; empty: the file's static pose), as PosedScene::bounds computes
// them: conservative morph bounds, skinned primitives from a posed evaluation of their base.
// `only`: the primitives of the nodes and meshes of that name; none drawn is an Error listing
// the names there are.
Bounds assetBounds(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights,
                   std::span<const glm::mat4> nodeWorlds, const std::string& only = {});

// The bounds `framing` puts in view for this request. Rest with a time: the union of the chosen
// animation's poses sampled over its span (its weights and nodes, not the request's overrides).
// Throws Error as resolveMeshWeights does, and for an unknown lookAt.
Bounds framingBounds(const MorphAsset& asset, const PoseRequest& request, const Framing& framing = {});

// The camera with its yaw measured from the asset's front: glTF models face +Z, VRM 0.x avatars
// -Z (MorphAsset::front), so that yaw 0 looks a character in the face either way.
Camera facingFront(const MorphAsset& asset, Camera camera);

}  // namespace sparsemorph
