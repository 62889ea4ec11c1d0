#pragma once
// The `cpu` method: what a renderer without GPU compute does. The sparse deltas of the active
// targets are accumulated on the CPU with several threads, the morphed vertices (MorphVertex,
// normals renormalized) are written straight into a host-visible vertex buffer (the upload), and
// the draw reads that buffer. Same math as the reference evaluator, in float.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

class CpuMorphTargets {
 public:
  // threads: 0 picks std::thread::hardware_concurrency().
  CpuMorphTargets(const GpuDevice& device, const MorphMesh& mesh, unsigned threads = 0);
  ~CpuMorphTargets();
  CpuMorphTargets(const CpuMorphTargets&) = delete;
  CpuMorphTargets& operator=(const CpuMorphTargets&) = delete;

  // Checked like MorphInstance::setWeights, then evaluates on the CPU and writes the vertex
  // buffer before returning. The previous draw reading outputVertexBuffer() must have finished.
  void setWeights(std::span<const float> weights);

  VkBuffer outputVertexBuffer() const;          // MorphVertex[vertexCount], host-visible
  std::vector<MorphVertex> readOutput() const;  // what the last setWeights wrote
  std::uint32_t vertexCount() const;
  unsigned threads() const;
  std::uint64_t hostBytes() const;    // the deltas the CPU reads
  std::uint64_t deviceBytes() const;  // the vertex buffer

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
