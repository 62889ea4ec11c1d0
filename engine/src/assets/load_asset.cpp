// The one entry point for every asset kind, by extension.
#include <algorithm>
#include <cctype>

#include "sparsemorph/assets/load_asset.h"
#include "sparsemorph/error.h"

namespace sparsemorph {

MorphAsset loadAsset(const std::filesystem::path& path, std::span<const std::filesystem::path> objTargets,
                     const LoadOptions& options) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") {
    if (objTargets.size() == 1 && std::filesystem::is_directory(objTargets[0])) {
      return loadObjTargetSet(path, objTargets[0], options);
    }
    return loadObjTargetSet(path, objTargets, options);
  }
  if (!objTargets.empty()) throw Error(path.string() + ": OBJ targets were given, but only a base .obj takes them");
  if (ext == ".gltf" || ext == ".glb" || ext == ".vrm") return loadGltf(path, options);  // VRM 0.x and 1.0 are GLB files
  throw Error(path.string() + ": unknown asset type '" + ext + "' (expected .gltf, .glb, .vrm or .obj)");
}

}  // namespace sparsemorph
