#pragma once
// A readable summary of an asset, for --info style output.
#include <string>

#include "sparsemorph/scene/asset.h"

namespace sparsemorph {

// Meshes, primitives, vertex counts, target names, per-target sparse delta counts and density,
// animations, and the device memory sparse records (deltaRecordBytes() each) and dense fp32
// position + normal storage need.
std::string describeAsset(const MorphAsset& asset);

}  // namespace sparsemorph
