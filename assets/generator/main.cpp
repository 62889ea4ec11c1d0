// make_head_asset OUT_DIR: writes the bundled head asset (head.glb, head.obj, targets/*.obj).
// `cmake --build build --target update_assets` regenerates assets/head/ in the source tree.
#include <cstdio>

#include "head_asset.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_head_asset OUT_DIR\n");
    return 2;
  }
  try {
    const auto asset = sparsemorph::assets::makeHeadAsset();
    sparsemorph::assets::writeHeadAsset(asset, argv[1]);
    std::printf("make_head_asset: %u vertices, %u targets, %llu deltas -> %s\n", asset.mesh.vertexCount(),
                asset.mesh.targetCount(), static_cast<unsigned long long>(asset.mesh.totalDeltaCount()), argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_head_asset: %s\n", e.what());
    return 1;
  }
  return 0;
}
