#pragma once
// A mesh's triangles reordered so that those whose three vertices no target moves come first:
// the renderer draws that prefix with its plain vertex stage and only the rest through a method's
// morphing one (VertexInputs::splitIndices). On lavapipe a morphing vertex stage costs every
// vertex it runs on, moved or not; the bundled head's triangles that can move reference 46% of
// its vertices, those its animation's active targets move in a frame 26% (the frame's split,
// TriangleGroups).
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sparsemorph/methods/morph_method.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {

struct StillTriangles {
  vk::GpuBuffer indices;              // the mesh's indices, still triangles first
  std::uint32_t plainIndexCount = 0;  // how many of them are still
  std::uint32_t indexCount = 0;       // all of them; 0 where one draw does it

  // Sets `in`'s split where it applies to a mesh of `geometryIndexCount` indices.
  void applyTo(VertexInputs& in, std::uint32_t geometryIndexCount) const {
    if (indexCount == 0 || indexCount != geometryIndexCount) return;
    in.splitIndices = indices.get();
    in.plainIndexCount = plainIndexCount;
  }
};

// Empty (indexCount 0) where the mesh is not indexed triangles or its triangles are all still or
// all moving. `moves(v)`: some stored record moves vertex v.
StillTriangles splitStillTriangles(const GpuDevice& device, std::span<const std::uint32_t> indices,
                                   const std::function<bool(std::uint32_t)>& moves, const std::string& label);

// The triangles labelled by the targets that move any of their vertices (up to 96 targets: three
// mask words), for a frame's split: the triangles the frame's active targets leave still first,
// each part in the mesh's order. Both keep it: sorting the triangles by their targets measured
// twice the cost of the stored split on lavapipe (the bundled head, 424 groups), which shades a
// vertex again wherever its triangles are far apart in the index stream.
struct TriangleGroups {
  using Mask = std::array<std::uint32_t, 3>;
  std::vector<std::uint32_t> indices;  // the mesh's
  std::vector<std::uint32_t> groupOf;  // each triangle's group
  std::vector<Mask> masks;             // each group's targets
  std::vector<std::uint32_t> sizes;    // each group's index count

  bool empty() const { return masks.size() < 2; }
  // Writes every index to `out` (indices.size() of them), those `active` leaves still first;
  // returns how many indices those are. O(groups + triangles).
  std::uint32_t split(const Mask& active, std::uint32_t* out) const;
};

// Empty where the mesh is not indexed triangles or all its triangles share one mask.
// `maskOf(v)`: the targets that move vertex v.
TriangleGroups groupTriangles(std::span<const std::uint32_t> indices,
                              const std::function<TriangleGroups::Mask(std::uint32_t)>& maskOf);

}  // namespace sparsemorph
