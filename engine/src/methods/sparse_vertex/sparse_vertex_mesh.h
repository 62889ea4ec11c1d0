#pragma once
// What every sparse-vertex morph of one mesh shares (sparse_vertex_method.cpp): the vertex
// table, the records and dense rows on the device (sparse_vertex_encoding.h), the targets'
// steps, the still-triangle splits, the method's set layout and the pose pipelines; and the
// shader variants the morphs pick between.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec4.hpp>

#include "methods/sparse_vertex/sparse_vertex_encoding.h"
#include "methods/sparse_vertex/still_triangles.h"
#include "sparse_vertex_interface.h"
#include "sparsemorph/methods/morph_method.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph::sparse_vertex {

// What every morph of one mesh shares: the vertex table and the records on the device, the
// targets' steps, the method's set layout and the pose pipeline.
struct SparseVertexMesh {
  GpuMesh base;
  std::string name;
  std::uint32_t vertexCount = 0;
  std::uint32_t targetCount = 0;
  std::uint32_t maskWords = 0;
  std::uint32_t recordTexels = 1;
  std::vector<glm::vec4> steps;        // per target: position, normal, tangent step
  std::vector<std::uint32_t> stored;   // per target: its deltas that are not zero (records or row entries)
  std::vector<detail::DenseRow> dense;  // the dense targets' rows, after the records
  std::vector<std::uint32_t> denseOf;   // per target: its entry in `dense`, or UINT32_MAX
  std::uint64_t records = 0;           // the sparse targets' records
  std::uint64_t denseEntries = 0;
  vk::GpuBuffer table;                 // R32G32B32A32_UINT: per vertex [offset, mask words], whole texels
  vk::GpuBuffer recordBuffer;          // R32G32B32A32_UINT records
  vk::GpuBuffer stepBuffer;            // R32G32B32A32_SFLOAT: `steps`, for mapped weights
  vk::GpuBuffer firsts;                // each row's first texel, where rows are longer than one
  VkBuffer vertexData = VK_NULL_HANDLE;  // the first texels as a vertex buffer (the table itself for one-texel rows)
  vk::BufferView tableView;
  vk::BufferView recordView;
  bool storageRecords = false;  // a table or records past one texel view: both read as storage
  // The pose pass's own bindings: base and output, and the tangents' two where the mesh has
  // tangents or reads texels (SM_SV_NO_TANGENTS: with table and records, 4 storage buffers).
  std::uint32_t poseBindings() const { return storageRecords && !base.hasTangents() ? 2u : std::uint32_t(SM_SV_POSE_BINDING_COUNT); }
  StillTriangles split;  // the triangles no record moves, drawn without the gather
  TriangleGroups groups;  // host weights: the triangles the frame's active targets leave still, per frame
  vk::BufferView stepView;
  vk::DescriptorSetLayout setLayout;   // the method's set: vertex stage and pose pass
  vk::DescriptorSetLayout poseLayout;  // the pose pass's own set
  vk::PipelineLayout posePipelineLayout;
  vk::Pipeline pose[2];  // the pose pass for host weights, and for mapped weights

  explicit SparseVertexMesh(GpuMesh gpu) : base(std::move(gpu)) {}
};

// A shader variant: the specialization constants SM_SV_SPEC_VARIANT and SM_SV_SPEC_DENSE_LENGTH.
// `pairs`: a vertex takes its records two at a time (sparse_vertex_gather.glsl), for poses with
// more than about one active record a vertex. `dense`: some dense entry is listed, `denseLength`
// the fixed length of their loop (0: to denseCount); `noSparse`: no sparse target is active.
struct Variant {
  bool mapped = false, pairs = false, dense = false, noSparse = false;
  std::uint32_t denseLength = 0;
};

std::vector<std::pair<std::uint32_t, std::int32_t>> specializationOf(const SparseVertexMesh& m, const Variant& v);

// The fixed dense-loop lengths (sparse_vertex_interface.h): the shortest that holds `count`
// entries, 0 past the longest (the loop runs to denseCount).
inline constexpr std::uint32_t kDenseLengths[] = {SM_SV_DENSE_LENGTHS};
std::uint32_t denseLengthFor(std::uint32_t count);

// Encodes and uploads the mesh (targets moving more than `denseAbove` of it as dense rows) and
// makes its pipelines.
std::shared_ptr<SparseVertexMesh> buildSparseVertexMesh(const MethodSetup& s, double denseAbove);

}  // namespace sparsemorph::sparse_vertex
