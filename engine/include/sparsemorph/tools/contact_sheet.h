#pragma once
// Tools built on the scene: a contact sheet for reviewing a rig.
//
// Layer `tools/` holds what the command-line tools and tests use beside the engine-facing core:
// contact sheets, asset summaries, procedural test meshes, the copy-bandwidth reference. It may
// use every layer below; nothing in the library uses it.
#include <cstdint>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/render/image.h"
#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/scene/posed_scene.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// One tile per target at weight 1 (the others zero), after a first tile with the base, in a grid
// of `columns` (0: about square), each labelled with the target's name. Every tile uses one
// camera, framed on all the poses. Throws Error when the sheet would exceed 16384 pixels a side
// or the label font (DejaVu Sans) is missing.
// `scene` says how the poses are morphed (its method: the tools' --method).
Image renderContactSheet(const GpuDevice& device, const MorphAsset& asset, const RenderSettings& tile,
                         std::uint32_t columns = 0, const SceneOptions& scene = {});

}  // namespace sparsemorph
