#pragma once
// Umbrella header: the whole public API of sparsemorph.
#include "sparsemorph/asset_pose.h"
#include "sparsemorph/dense_morph.h"
#include "sparsemorph/error.h"
#include "sparsemorph/image_io.h"
#include "sparsemorph/morph_asset.h"
#include "sparsemorph/morph_evaluator.h"
#include "sparsemorph/morph_mesh.h"
#include "sparsemorph/procedural_mesh.h"
#include "sparsemorph/reference_evaluator.h"
#include "sparsemorph/renderer.h"
#include "sparsemorph/vulkan_context.h"
