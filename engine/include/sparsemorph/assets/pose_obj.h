#pragma once
// A posed asset written as OBJ: the baked pose, itself a valid target for the same rig.
#include <ostream>
#include <vector>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/morph/gpu_mesh.h"

namespace sparsemorph {

// glTF: one `o mesh<M>_prim<P>` group per primitive in file order, `v` lines in the primitive's
// vertex order in mesh-local coordinates, then `vn`, then faces. An OBJ set: one group whose `v`
// lines follow the base OBJ's `v` lines, so the result is itself a valid target for the same rig.
// `pose` holds the vertices per primitive in file order (evaluateAssetPose).
void writePoseObj(const MorphAsset& asset, const std::vector<std::vector<MorphVertex>>& pose, std::ostream& out);

}  // namespace sparsemorph
