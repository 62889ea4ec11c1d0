#pragma once
// The library's assets part (CMake target sparsemorph::assets, with the scene part and the core):
// glTF 2.0 / GLB / VRM and OBJ target sets in (tinygltf with Draco, meshoptimizer), baked poses
// and image files (OpenImageIO) out.
#include "sparsemorph/scene.h"

#include "sparsemorph/assets/image_io.h"
#include "sparsemorph/assets/load_asset.h"
#include "sparsemorph/assets/pose_obj.h"
