#pragma once
// The sparse evaluator's passes each bind only what they read and write (the bindings of
// morph_interface.h; the modules under shaders/methods/sparse/ declare no others): one descriptor
// set layout and pipeline layout per kind of pass, so that a mesh without tangents or skin whose
// records fit one texel view runs every pass within the spec's minimum of 4 storage buffers a
// stage (maxPerStageDescriptorStorageBuffers counts every binding of a pipeline layout).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "morph_interface.h"
#include "sparsemorph/vulkan/gpu_device.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph {

enum class SparsePass : std::uint8_t {
  Compact,            // weights, active list, state, ranges; target and member tables as texels
  AccumulateTexels,   // active list, ranges, accumulator; state as a uniform; records as texels
  AccumulateStorage,  // the same with the records' SM_MAX_SEGMENTS storage segments
  AccumulateOneSegment,  // the same with one storage segment (4 storage buffers)
  FinalizePlain,      // accumulator, base, output; state as a uniform
  FinalizeFull,       // the same with base and output tangents, skin influences and joints
  FinalizeTangents,   // accumulator, base and output tangents (after FinalizePlain)
  FinalizeSkinned,    // FinalizePlain's and the skin influences; the joints as a uniform
  FinalizeTangentsSkinned,  // FinalizeTangents' and the skin's, as FinalizeSkinned (after it)
};
inline constexpr std::size_t kSparsePassKinds = 9;

struct PassBinding {
  std::uint32_t binding = 0;
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  std::uint32_t count = 1;
};
std::span<const PassBinding> passBindings(SparsePass pass);
std::uint32_t storageBuffersOf(SparsePass pass);
// How accumulate reads a batch's records: from one texel view (`storage` false), else from its
// `segments` storage segments.
SparsePass accumulatePassFor(bool storage, std::size_t segments);
// For errors: "the accumulate pass (records from storage segments)".
std::string passName(SparsePass pass);
// The fewest storage buffers a stage any mesh needs (the compact pass's).
std::uint32_t fewestSparseStorageBuffers();

// Error naming the pass, its count and the device's limit where the pass binds more storage
// buffers than maxPerStageDescriptorStorageBuffers or maxDescriptorSetStorageBuffers allow.
void requirePassFits(const VkPhysicalDeviceLimits& limits, SparsePass pass, const std::string& where);
bool passFits(const VkPhysicalDeviceLimits& limits, SparsePass pass);

struct PassLayout {
  vk::DescriptorSetLayout set;
  vk::PipelineLayout pipeline;  // the set and the push constants (CompactParams, FinalizeParams)
};
PassLayout createPassLayout(VkDevice device, SparsePass pass);

// What one set of a pass binds, by binding number: a buffer range or a texel view; the delta
// array's segments (its unused slots repeat the first: every descriptor of an array must be valid).
struct PassResources {
  std::array<VkDescriptorBufferInfo, SM_BINDING_COUNT> buffers{};
  std::array<VkBufferView, SM_BINDING_COUNT> texels{};
  std::vector<VkDescriptorBufferInfo> segments;
};
void writePassSet(const GpuDevice& device, VkDescriptorSet set, SparsePass pass, const PassResources& resources);
// Adds `sets` sets of `pass` to a descriptor pool's sizes.
void addPoolSizes(std::vector<VkDescriptorPoolSize>& sizes, SparsePass pass, std::uint32_t sets);

}  // namespace sparsemorph
