#pragma once
// Small hand-made meshes shared by the tests.
#include <sparsemorph/morph/morph_mesh.h>

namespace sparsemorph::test {

// Three vertices on the x axis, unit +z normals, two targets:
//   "lift"  moves vertex 0 by (0, 1, 0) and vertex 2 by (0, 2, 0), with normal deltas
//   "push"  moves vertex 2 by (1, 0, 0), no normal deltas
inline MorphMesh makeTriangleMesh() {
  MorphMesh mesh;
  mesh.name = "triangle.test";
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  mesh.indices = {0, 1, 2};
  mesh.targets.push_back({"lift", {{0, {0, 1, 0}, {0, 1, -1}}, {2, {0, 2, 0}, {1, 0, -1}}}});
  mesh.targets.push_back({"push", {{2, {1, 0, 0}, {0, 0, 0}}}});
  return mesh;
}

}  // namespace sparsemorph::test
