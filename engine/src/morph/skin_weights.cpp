#include "sparsemorph/morph/skin_weights.h"

#include <cstring>

#include "sparsemorph/error.h"

namespace sparsemorph {

void checkSkinCoverage(const SkinWeights& skin, std::uint32_t vertexCount, const std::string& where) {
  if (skin.joints.size() != std::size_t(vertexCount) * skin.influences || skin.weights.size() != skin.joints.size()) {
    throw Error(where + ": " + std::to_string(skin.joints.size()) + " joint influences (" +
                std::to_string(skin.weights.size()) + " weights) for " + std::to_string(vertexCount) + " vertices of " +
                std::to_string(skin.influences) + " each");
  }
}

std::vector<std::uint32_t> packInfluences(const SkinWeights& skin) {
  std::vector<std::uint32_t> packed;
  packed.reserve(skin.joints.size() * 2);
  for (std::size_t k = 0; k < skin.joints.size() && k < skin.weights.size(); ++k) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &skin.weights[k], sizeof bits);
    packed.insert(packed.end(), {skin.joints[k], bits});
  }
  return packed;
}

}  // namespace sparsemorph
