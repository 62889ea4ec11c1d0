// The device copy of a mesh's base, shared by every method (gpu_mesh.h).
#include "sparsemorph/morph/gpu_mesh.h"

#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include "sparsemorph/error.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {

struct GpuMesh::Impl {
  GpuDevice device{};
  std::string name;
  std::uint32_t vertexCount = 0;
  std::uint32_t targetCount = 0;
  std::uint32_t indexCount = 0;
  std::uint32_t skinInfluences = 0;
  std::uint32_t skinJoints = 0;
  vk::GpuBuffer base;
  vk::GpuBuffer tangents;  // empty without tangents
  vk::GpuBuffer indices;   // empty for non-indexed meshes
  vk::GpuBuffer uvs;       // empty without uvs
  vk::GpuBuffer skin;      // empty without a skin
  // Methods' shared data by key; weak, so that it goes with the last morph holding it.
  mutable std::mutex mutex;
  mutable std::map<std::string, std::weak_ptr<void>, std::less<>> methodData;
};

namespace {

template <typename T>
std::span<const std::byte> bytesOf(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

// A buffer holding `data`, or an empty one for no data.
template <typename T>
vk::GpuBuffer uploaded(const GpuDevice& device, const std::vector<T>& data, VkBufferUsageFlags usage,
                       const std::string& label, bool staging) {
  if (data.empty()) return {};
  vk::GpuBuffer b(device, data.size() * sizeof(T), usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::DeviceLocal,
                  label);
  b.upload(bytesOf(data), staging);
  return b;
}

std::vector<std::uint32_t> checkedInfluences(const SkinWeights& skin, std::uint32_t vertexCount, const std::string& name) {
  checkSkinCoverage(skin, vertexCount, name + ": the skin");
  if (skin.influences > 64) {
    throw Error(name + ": the skin has " + std::to_string(skin.influences) + " influences per vertex; at most 64");
  }
  for (std::size_t k = 0; k < skin.weights.size(); ++k) {
    if (!std::isfinite(skin.weights[k])) throw Error(name + ": skin weight " + std::to_string(k) + " is not finite");
  }
  return packInfluences(skin);
}

}  // namespace

GpuMesh::GpuMesh(const GpuDevice& device, const MorphMesh& mesh, const GpuMeshOptions& options)
    : impl_(std::make_shared<Impl>()) {
  validate(mesh);
  Impl& m = *impl_;
  m.device = device;
  m.name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  m.vertexCount = mesh.vertexCount();
  m.targetCount = mesh.targetCount();
  const bool staging = options.uploadThroughStaging;
  std::vector<MorphVertex> base(mesh.vertexCount());
  for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    std::memcpy(base[v].position, &mesh.positions[v], sizeof base[v].position);
    std::memcpy(base[v].normal, &mesh.normals[v], sizeof base[v].normal);
  }
  if (base.empty()) base.emplace_back();  // no zero-sized buffers; vertexCount says 0
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  m.base = uploaded(device, base, storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                    m.name + " base vertices", staging);
  m.tangents = uploaded(device, mesh.tangents, storage, m.name + " base tangents", staging);
  m.uvs = uploaded(device, mesh.uvs, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, m.name + " uvs", staging);
  m.indices = uploaded(device, mesh.indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, m.name + " indices", staging);
  m.indexCount = static_cast<std::uint32_t>(mesh.indices.size());
  if (options.skin && !options.skin->empty()) {
    const std::vector<std::uint32_t> packed = checkedInfluences(*options.skin, m.vertexCount, m.name);
    m.skin = uploaded(device, packed, storage, m.name + " skin influences", staging);
    m.skinInfluences = options.skin->influences;
    m.skinJoints = std::uint32_t(options.skin->maxJoint) + 1;
  } else if (options.skin) {
    checkSkinCoverage(*options.skin, m.vertexCount, m.name + ": the skin");
  }
}

const GpuDevice& GpuMesh::device() const { return impl_->device; }
const std::string& GpuMesh::name() const { return impl_->name; }
std::uint32_t GpuMesh::vertexCount() const { return impl_->vertexCount; }
std::uint32_t GpuMesh::targetCount() const { return impl_->targetCount; }
bool GpuMesh::hasTangents() const { return impl_->tangents.get() != VK_NULL_HANDLE; }
VkBuffer GpuMesh::baseVertexBuffer() const { return impl_->base.get(); }
VkBuffer GpuMesh::baseTangentBuffer() const { return impl_->tangents.get(); }
VkBuffer GpuMesh::indexBuffer() const { return impl_->indices.get(); }
std::uint32_t GpuMesh::indexCount() const { return impl_->indexCount; }
VkBuffer GpuMesh::uvBuffer() const { return impl_->uvs.get(); }
VkBuffer GpuMesh::skinBuffer() const { return impl_->skin.get(); }
std::uint32_t GpuMesh::skinInfluences() const { return impl_->skinInfluences; }
std::uint32_t GpuMesh::skinJointCount() const { return impl_->skinJoints; }
MeshGeometry GpuMesh::geometry() const { return {indexBuffer(), indexCount(), vertexCount(), uvBuffer()}; }
std::uint64_t GpuMesh::deviceBytes() const {
  const Impl& m = *impl_;
  return m.base.size() + m.tangents.size() + m.indices.size() + m.uvs.size() + m.skin.size();
}

std::shared_ptr<void> GpuMesh::sharedData(std::string_view key, const std::function<std::shared_ptr<void>()>& make) const {
  const std::lock_guard lock(impl_->mutex);
  auto it = impl_->methodData.find(key);
  if (it != impl_->methodData.end()) {
    if (std::shared_ptr<void> held = it->second.lock()) return held;
  }
  std::shared_ptr<void> made = make();
  impl_->methodData.insert_or_assign(std::string(key), made);
  return made;
}

}  // namespace sparsemorph
