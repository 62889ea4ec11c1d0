#pragma once
// The library's scene part (CMake target sparsemorph::scene, with the core): the asset data model
// (meshes with targets, nodes, skins, animations, expressions), animation sampling, skinning on
// the host, framing, and the scene that poses and draws a whole asset. No file format and no
// dependency beyond the core's: a scene built by hand, or by a loader of the assets part, is
// posed and drawn the same way.
#include "sparsemorph/core.h"

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/scene/asset_renderer.h"
#include "sparsemorph/scene/framing.h"
#include "sparsemorph/scene/posed_scene.h"
#include "sparsemorph/scene/skinning.h"
