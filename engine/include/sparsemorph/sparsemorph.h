#pragma once
// Umbrella header: the whole public API of sparsemorph, layer by layer (docs/ARCHITECTURE.md).
#include "sparsemorph/core.h"

#include "sparsemorph/vulkan/context.h"

#include "sparsemorph/morph/delta_pruning.h"
#include "sparsemorph/morph/reference_evaluator.h"

#include "sparsemorph/assets/morph_asset.h"
#include "sparsemorph/assets/pose_obj.h"
#include "sparsemorph/assets/skinning.h"

#include "sparsemorph/methods/cpu_morph.h"
#include "sparsemorph/methods/dense_morph.h"

#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/image.h"
#include "sparsemorph/render/image_io.h"
#include "sparsemorph/render/offscreen_renderer.h"

#include "sparsemorph/scene/posed_scene.h"

#include "sparsemorph/tools/asset_summary.h"
#include "sparsemorph/tools/contact_sheet.h"
#include "sparsemorph/tools/copy_probe.h"
#include "sparsemorph/tools/cost_model.h"
#include "sparsemorph/tools/procedural_mesh.h"
