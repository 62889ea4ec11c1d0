#pragma once
// Posing a whole asset: weights from defaults, animation time and overrides; GPU evaluation of
// every primitive; the baked pose written as OBJ; a readable summary of the asset.
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "sparsemorph/morph_asset.h"
#include "sparsemorph/morph_evaluator.h"
#include "sparsemorph/renderer.h"

namespace sparsemorph {

struct PoseRequest {
  std::vector<std::pair<std::string, float>> namedWeights;      // --weight NAME=VALUE
  std::vector<std::pair<std::uint32_t, float>> indexedWeights;  // --weight-index I=VALUE
  std::optional<float> time;                                    // --time T
  std::string animation;                                        // --animation NAME (empty: the first)
};

// One weights array per asset mesh: the weights of the first node that draws it (else the mesh's
// defaults), then the animation sampled at `time`, then the overrides, which apply to every mesh
// with such a target. Throws Error for a target name no mesh has (listing the valid ones), an
// index no mesh has, an unknown animation (listing them), a time without animations, or
// non-finite values.
std::vector<std::vector<float>> resolveMeshWeights(const MorphAsset& asset, const PoseRequest& request);

// Evaluates every primitive on the GPU with its mesh's weights (finalized output); returns the
// vertices per primitive, meshes and primitives in file order. Validation messages, if the device
// has a validation layer, are the caller's to check.
std::vector<std::vector<MorphVertex>> evaluateAssetPose(const GpuDevice& device, const MorphAsset& asset,
                                                        const std::vector<std::vector<float>>& meshWeights);

// Renders the posed asset: every node draws its mesh's primitives with the node's world transform
// and the material's base colour, framed on the conservative bounds of the posed meshes. An asset
// without nodes draws each mesh once, untransformed.
// `method` picks the morph evaluation (sparse, or a dense baseline). With dense-attribute,
// `droppedTargets` (optional) receives how many active targets did not fit the attribute slots.
Image renderAssetPose(const GpuDevice& device, const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights,
                      const RenderSettings& settings, MorphMethod method = MorphMethod::Sparse,
                      std::uint32_t* droppedTargets = nullptr);

// A contact sheet for reviewing a rig: one tile per target at weight 1 (the others zero), after a
// first tile with the base, in a grid of `columns` (0: about square), each labelled with the
// target's name. Every tile uses one camera, framed on all the poses.
Image renderContactSheet(const GpuDevice& device, const MorphAsset& asset, const RenderSettings& tile,
                         std::uint32_t columns = 0);

// The baked pose as OBJ. glTF: one `o mesh<M>_prim<P>` group per primitive in file order, `v`
// lines in the primitive's vertex order in mesh-local coordinates, then `vn`, then faces. An OBJ
// set: one group whose `v` lines follow the base OBJ's `v` lines, so the result is itself a valid
// target for the same rig.
void writePoseObj(const MorphAsset& asset, const std::vector<std::vector<MorphVertex>>& pose, std::ostream& out);

// Meshes, primitives, vertex counts, target names, per-target sparse delta counts and density,
// animations, and the device memory sparse and dense storage need.
std::string describeAsset(const MorphAsset& asset);

}  // namespace sparsemorph
