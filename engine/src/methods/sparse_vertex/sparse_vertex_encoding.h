#pragma once
// The sparse-vertex method's device data built from a mesh (layout in
// shaders/sparse_vertex_interface.h): the vertex table, the sparse targets' records vertex-major,
// and after them the dense targets' rows (morph/target_encoding.h), each target's steps. Pure CPU
// code, tested directly.
#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

#include "morph/target_encoding.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph::detail {

// A vertex's row in the table: its offset and mask words, rounded up to whole 16-byte texels.
inline std::uint32_t rowWords(std::uint32_t maskWords) { return (maskWords + 4) / 4 * 4; }

struct DenseRow {
  std::uint32_t target = 0;
  std::uint32_t firstRecord = 0;  // its entry for firstVertex, in records (texels / recordTexels)
  std::uint32_t firstVertex = 0;
  std::uint32_t vertices = 0;
};

struct SparseVertexData {
  std::uint32_t maskWords = 1;
  std::uint32_t recordTexels = 1;  // 2 with tangents
  std::vector<std::uint32_t> table;    // per vertex [offset, mask words of its sparse targets], whole texels
  std::vector<std::uint32_t> records;  // 4 words a texel: the sparse records, then the dense rows
  std::vector<std::uint32_t> moves;    // per vertex maskWords words: every target that moves it, dense ones too
  std::vector<glm::vec4> steps;        // per target: position, normal, tangent step
  std::vector<std::uint32_t> stored;   // per target: its deltas that are not zero (records or row entries)
  std::vector<DenseRow> dense;
  std::vector<std::uint32_t> denseOf;  // per target: its entry in `dense`, or UINT32_MAX
  std::uint64_t sparseRecords = 0;     // records before the dense rows
  std::uint64_t denseEntries = 0;
};

// Vertex-major: each vertex's records in target order, and its mask bits in the same order, so
// that a record's index is the vertex's offset plus the mask bits below its target. Targets that
// move more than `denseAbove` of the vertices (at most maxDense of them) are rows instead.
SparseVertexData encodeSparseVertex(const MorphMesh& mesh, double denseAbove, std::uint32_t maxDense);

}  // namespace sparsemorph::detail
