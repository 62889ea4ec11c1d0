#pragma once
// The library's assets part (CMake target sparsemorph::assets, with the core): glTF 2.0 / GLB /
// VRM and OBJ target sets in, baked poses and image files out, skins and animation sampling, and
// the scene that poses and draws a whole asset.
#include "sparsemorph/core.h"

#include "sparsemorph/assets/image_io.h"
#include "sparsemorph/assets/morph_asset.h"
#include "sparsemorph/assets/pose_obj.h"
#include "sparsemorph/assets/skinning.h"
#include "sparsemorph/scene/framing.h"
#include "sparsemorph/scene/posed_scene.h"
