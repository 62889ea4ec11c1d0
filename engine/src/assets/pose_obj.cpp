// The baked pose of an asset written as OBJ.
#include "sparsemorph/assets/pose_obj.h"

#include <cstdio>

namespace sparsemorph {

void writePoseObj(const MorphAsset& asset, const std::vector<std::vector<MorphVertex>>& pose, std::ostream& out) {
  out << "# baked by sparsemorph from " << asset.source << "\n";
  char line[160];
  std::size_t offset = 1;  // OBJ indices are 1-based and global
  std::size_t p = 0;
  for (const AssetMesh& mesh : asset.meshes) {
    for (const AssetPrimitive& prim : mesh.primitives) {
      const std::vector<MorphVertex>& verts = pose.at(p++);
      const MorphMesh& g = prim.geometry;
      out << "o mesh" << prim.mesh << "_prim" << prim.primitive << "\n";
      // glTF: the primitive's own vertices. OBJ set: one vertex per base `v` line (the first
      // vertex made from it; every vertex split from one `v` has the same morphed position).
      std::vector<std::uint32_t> order;
      std::vector<std::uint32_t> remap(verts.size());
      if (prim.sourcePositions.empty()) {
        for (std::uint32_t v = 0; v < verts.size(); ++v) order.push_back(remap[v] = v);
      } else {
        order.assign(prim.sourcePositionCount, UINT32_MAX);
        for (std::uint32_t r = 0; r < verts.size(); ++r) {
          const std::uint32_t v = prim.sourcePositions[r];
          if (order[v] == UINT32_MAX) order[v] = r;
          remap[r] = v;
        }
      }
      for (std::uint32_t r : order) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", verts[r].position[0], verts[r].position[1],
                      verts[r].position[2]);
        out << line;
      }
      for (std::uint32_t r : order) {
        std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", verts[r].normal[0], verts[r].normal[1],
                      verts[r].normal[2]);
        out << line;
      }
      const std::size_t corners = g.indices.empty() ? verts.size() / 3 * 3 : g.indices.size();
      for (std::size_t i = 0; i + 2 < corners; i += 3) {
        out << "f";
        for (int k = 0; k < 3; ++k) {
          const std::size_t r = g.indices.empty() ? i + k : g.indices[i + k];
          const std::size_t index = remap[r] + offset;
          out << ' ' << index << "//" << index;
        }
        out << "\n";
      }
      offset += order.size();
    }
  }
}

}  // namespace sparsemorph
