#pragma once
// The bundled default asset: a head with the 52 ARKit face targets, a base-colour texture and a
// looping weights animation, built procedurally (no third-party data, see head_model.h),
// written as .glb and as an OBJ set (geometry only).
#include <filesystem>
#include <string>
#include <vector>

#include <sparsemorph/morph/morph_mesh.h>

namespace sparsemorph::assets {

struct HeadAsset {
  MorphMesh mesh;                              // render vertices (uv seam and slits split), targets
  std::vector<std::uint32_t> objPosition;      // render vertex -> unique position (OBJ `v`)
  std::vector<glm::vec3> objPositions;         // unique positions of the base
  std::vector<std::vector<glm::vec3>> objTargetPositions;  // per target, unique positions
  std::vector<float> animationTimes;           // seconds; the last key repeats the first
  std::vector<std::vector<float>> animationWeights;  // per key, one weight per target
  std::vector<std::uint8_t> texturePng;        // base colour, sRGB, embedded in the .glb
};

HeadAsset makeHeadAsset();

// Writes head.glb, head.obj and targets/<name>.obj into `directory`. Deterministic bytes.
void writeHeadAsset(const HeadAsset& asset, const std::filesystem::path& directory);

}  // namespace sparsemorph::assets
