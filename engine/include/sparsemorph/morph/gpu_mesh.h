#pragma once
// A mesh on the device, whatever the morph method: the base vertices, tangents, indices, uvs and
// skin influences, uploaded once and shared by every method and every morph of that mesh.
//
// A method builds what it needs beside it: the sparse method its evaluator (methods/sparse/morph_evaluator.h,
// the quantized sparse records and the compute pipelines), the dense methods their dense records,
// the cpu method its host deltas. Nothing here needs more of the device than storage and vertex
// buffers, so a device without 64-bit atomics holds a GpuMesh and runs the dense and cpu methods.
//
// GpuMesh is a handle: copies share one upload, which lives while any copy (or anything that
// holds one, such as a MorphEvaluator) does.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include <vulkan/vulkan.h>

#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/morph/skin_weights.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Layout of the base vertex buffer and of every method's morphed vertices: 24 bytes, bind as two
// R32G32B32_SFLOAT attributes.
struct MorphVertex {
  float position[3];
  float normal[3];
};

// The mesh as drawn, whatever the morph method.
struct MeshGeometry {
  VkBuffer indices = VK_NULL_HANDLE;  // uint32 triangles, or VK_NULL_HANDLE (non-indexed)
  std::uint32_t indexCount = 0;
  std::uint32_t vertexCount = 0;
  VkBuffer uvs = VK_NULL_HANDLE;  // vec2 per vertex (TEXCOORD_0), or VK_NULL_HANDLE
};

struct GpuMeshOptions {
  // A skinned mesh's joint influences (read during construction only; must cover every vertex),
  // for methods that skin in their own pass (the finalized sparse path).
  const SkinWeights* skin = nullptr;
  bool uploadThroughStaging = false;  // a staging copy even where memory is host-visible
};

class GpuMesh {
 public:
  // Validates the mesh (validate() in morph_mesh.h) and uploads its base. Throws Error naming the
  // mesh on bad data, and the buffer on too little device memory; nothing is half-created.
  GpuMesh(const GpuDevice& device, const MorphMesh& mesh, const GpuMeshOptions& options = {});

  const GpuDevice& device() const;
  const std::string& name() const;  // the mesh's name, or "mesh"
  std::uint32_t vertexCount() const;
  std::uint32_t targetCount() const;
  bool hasTangents() const;
  VkBuffer baseVertexBuffer() const;   // MorphVertex[vertexCount]: vertex, storage and transfer-source usage
  VkBuffer baseTangentBuffer() const;  // vec4[vertexCount] (storage), or VK_NULL_HANDLE without tangents
  VkBuffer indexBuffer() const;        // uint32 triangles, or VK_NULL_HANDLE (non-indexed)
  std::uint32_t indexCount() const;    // 0 for a non-indexed mesh
  VkBuffer uvBuffer() const;           // vec2 per vertex, or VK_NULL_HANDLE
  // Packed joint influences (shaders/skin_interface.h, storage), or VK_NULL_HANDLE without a skin.
  VkBuffer skinBuffer() const;
  std::uint32_t skinInfluences() const;  // per vertex; 0 without a skin
  std::uint32_t skinJointCount() const;  // the joints the influences name (largest + 1); 0 without a skin
  MeshGeometry geometry() const;
  std::uint64_t deviceBytes() const;  // every buffer above

  // What one method shares between all its morphs of this mesh (the sparse method's evaluator):
  // made by `make` when no morph holds one under `key`, else the one they hold. The mesh keeps
  // only a weak reference, so the data goes with the last morph that holds it.
  template <typename T, typename Make>
  std::shared_ptr<T> methodData(std::string_view key, Make&& make) const {
    return std::static_pointer_cast<T>(sharedData(key, [&]() -> std::shared_ptr<void> { return make(); }));
  }

  struct Impl;

 private:
  std::shared_ptr<void> sharedData(std::string_view key, const std::function<std::shared_ptr<void>()>& make) const;
  std::shared_ptr<Impl> impl_;
};

}  // namespace sparsemorph
