#pragma once
// A mesh's triangles reordered so that those whose three vertices no target moves come first:
// the renderer draws that prefix with its plain vertex stage and only the rest through a method's
// morphing one (VertexInputs::splitIndices). On lavapipe a morphing vertex stage costs every
// vertex it runs on, moved or not; the bundled head's triangles that can move reference 46% of
// its vertices.
#include <cstdint>
#include <functional>
#include <span>
#include <string>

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

}  // namespace sparsemorph
