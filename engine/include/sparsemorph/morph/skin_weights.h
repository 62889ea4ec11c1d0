#pragma once
// Joint influences of a skinned mesh: what linear blend skinning reads per vertex. Mesh data like
// the uvs, so the evaluator's finalize pass (methods/sparse/morph_evaluator.h), the renderer's vertex stage and
// the host (scene/skinning.h) all take the same struct.
#include <cstdint>
#include <string>
#include <vector>

namespace sparsemorph {

// A primitive's joint influences (glTF JOINTS_n / WEIGHTS_n): `influences` per vertex (4 per
// attribute set), joint indices into its node's skin, weights summing to 1 (renormalized at load;
// a vertex whose weights are all zero keeps them, and skinning then leaves it where it is).
struct SkinWeights {
  std::uint32_t influences = 0;
  std::vector<std::uint16_t> joints;  // vertexCount * influences
  std::vector<float> weights;         // vertexCount * influences
  std::uint16_t maxJoint = 0;         // the largest joint index with a nonzero weight
  bool empty() const { return influences == 0; }
};

// Throws Error naming `where` when the influences do not cover `vertexCount` vertices.
void checkSkinCoverage(const SkinWeights& skin, std::uint32_t vertexCount, const std::string& where);

// The influences as the shaders read them (shaders/skin_interface.h): (joint, weight bits) pairs.
std::vector<std::uint32_t> packInfluences(const SkinWeights& skin);

}  // namespace sparsemorph
