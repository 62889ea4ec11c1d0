#include "methods/sparse/pass_layouts.h"

#include <algorithm>

#include "sparsemorph/error.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {
namespace {

constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr VkDescriptorType kUniform = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
constexpr VkDescriptorType kTexels = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;

// Each list is what its modules declare (morph_compact.comp, accumulate_pass.glsl, morph_finalize.comp).
constexpr PassBinding kCompact[] = {{SM_BINDING_WEIGHTS, kStorage},  {SM_BINDING_TARGETS, kTexels},
                                    {SM_BINDING_ACTIVE, kStorage},   {SM_BINDING_STATE, kStorage},
                                    {SM_BINDING_MEMBERS, kTexels},   {SM_BINDING_RANGES, kStorage}};
constexpr PassBinding kAccumulateTexels[] = {{SM_BINDING_ACTIVE, kStorage}, {SM_BINDING_STATE, kUniform},
                                             {SM_BINDING_ACCUM, kStorage},  {SM_BINDING_RANGES, kStorage},
                                             {SM_BINDING_DELTA_TEXELS, kTexels}};
constexpr PassBinding kAccumulateStorage[] = {{SM_BINDING_ACTIVE, kStorage}, {SM_BINDING_STATE, kUniform},
                                              {SM_BINDING_ACCUM, kStorage},  {SM_BINDING_RANGES, kStorage},
                                              {SM_BINDING_DELTAS, kStorage, SM_MAX_SEGMENTS}};
constexpr PassBinding kAccumulateOneSegment[] = {{SM_BINDING_ACTIVE, kStorage}, {SM_BINDING_STATE, kUniform},
                                                 {SM_BINDING_ACCUM, kStorage},  {SM_BINDING_RANGES, kStorage},
                                                 {SM_BINDING_DELTAS, kStorage, 1}};
constexpr PassBinding kFinalizePlain[] = {{SM_BINDING_STATE, kUniform}, {SM_BINDING_ACCUM, kStorage},
                                          {SM_BINDING_BASE, kStorage},  {SM_BINDING_OUTPUT, kStorage}};
constexpr PassBinding kFinalizeFull[] = {{SM_BINDING_STATE, kUniform},          {SM_BINDING_ACCUM, kStorage},
                                         {SM_BINDING_BASE, kStorage},           {SM_BINDING_OUTPUT, kStorage},
                                         {SM_BINDING_BASE_TANGENTS, kStorage},  {SM_BINDING_OUTPUT_TANGENTS, kStorage},
                                         {SM_BINDING_INFLUENCES, kStorage},     {SM_BINDING_JOINTS, kStorage}};

constexpr PassBinding kFinalizeTangents[] = {{SM_BINDING_STATE, kUniform}, {SM_BINDING_ACCUM, kStorage},
                                             {SM_BINDING_BASE_TANGENTS, kStorage}, {SM_BINDING_OUTPUT_TANGENTS, kStorage}};

constexpr PassBinding kFinalizeSkinned[] = {{SM_BINDING_STATE, kUniform},      {SM_BINDING_ACCUM, kStorage},
                                            {SM_BINDING_BASE, kStorage},       {SM_BINDING_OUTPUT, kStorage},
                                            {SM_BINDING_INFLUENCES, kStorage}, {SM_BINDING_JOINTS, kUniform}};
constexpr PassBinding kFinalizeTangentsSkinned[] = {
    {SM_BINDING_STATE, kUniform},      {SM_BINDING_ACCUM, kStorage},  {SM_BINDING_BASE_TANGENTS, kStorage},
    {SM_BINDING_OUTPUT_TANGENTS, kStorage}, {SM_BINDING_INFLUENCES, kStorage}, {SM_BINDING_JOINTS, kUniform}};

}  // namespace

std::span<const PassBinding> passBindings(SparsePass pass) {
  switch (pass) {
    case SparsePass::Compact: return kCompact;
    case SparsePass::AccumulateTexels: return kAccumulateTexels;
    case SparsePass::AccumulateStorage: return kAccumulateStorage;
    case SparsePass::AccumulateOneSegment: return kAccumulateOneSegment;
    case SparsePass::FinalizePlain: return kFinalizePlain;
    case SparsePass::FinalizeFull: return kFinalizeFull;
    case SparsePass::FinalizeTangents: return kFinalizeTangents;
    case SparsePass::FinalizeSkinned: return kFinalizeSkinned;
    case SparsePass::FinalizeTangentsSkinned: return kFinalizeTangentsSkinned;
  }
  throw Error("sparse evaluator: unknown pass");
}

std::uint32_t storageBuffersOf(SparsePass pass) {
  std::uint32_t n = 0;
  for (const PassBinding& b : passBindings(pass)) n += b.type == kStorage ? b.count : 0;
  return n;
}

std::string passName(SparsePass pass) {
  switch (pass) {
    case SparsePass::Compact: return "compact pass";
    case SparsePass::AccumulateTexels: return "accumulate pass";
    case SparsePass::AccumulateStorage:
      return "accumulate pass (its records pass one texel view: read from " + std::to_string(SM_MAX_SEGMENTS) +
             " storage segments)";
    case SparsePass::AccumulateOneSegment: return "accumulate pass (its records pass one texel view: one storage segment)";
    case SparsePass::FinalizePlain: return "finalize pass";
    case SparsePass::FinalizeFull: return "finalize pass (with tangents or skin)";
    case SparsePass::FinalizeTangents: return "finalize pass of the tangents";
    case SparsePass::FinalizeSkinned: return "finalize pass (skinned, its joints a uniform block)";
    case SparsePass::FinalizeTangentsSkinned: return "finalize pass of the tangents (skinned, its joints a uniform block)";
  }
  return "pass";
}

SparsePass accumulatePassFor(bool storage, std::size_t segments) {
  if (!storage) return SparsePass::AccumulateTexels;
  return segments == 1 ? SparsePass::AccumulateOneSegment : SparsePass::AccumulateStorage;
}

std::uint32_t fewestSparseStorageBuffers() {
  std::uint32_t most = 0;  // every mesh runs compact, and at least the lightest of the others
  for (SparsePass p : {SparsePass::Compact, SparsePass::AccumulateTexels, SparsePass::FinalizePlain}) {
    most = std::max(most, storageBuffersOf(p));
  }
  return most;
}

bool passFits(const VkPhysicalDeviceLimits& limits, SparsePass pass) {
  return storageBuffersOf(pass) <= std::min(limits.maxPerStageDescriptorStorageBuffers, limits.maxDescriptorSetStorageBuffers);
}

void requirePassFits(const VkPhysicalDeviceLimits& limits, SparsePass pass, const std::string& where) {
  const std::uint32_t n = storageBuffersOf(pass);
  const std::uint32_t allowed = std::min(limits.maxPerStageDescriptorStorageBuffers, limits.maxDescriptorSetStorageBuffers);
  if (n > allowed) {
    throw Error(where + ": the sparse evaluator's " + passName(pass) + " binds " + std::to_string(n) +
                " storage buffers, the device allows " + std::to_string(allowed) +
                " a stage (maxPerStageDescriptorStorageBuffers " + std::to_string(limits.maxPerStageDescriptorStorageBuffers) +
                ", maxDescriptorSetStorageBuffers " + std::to_string(limits.maxDescriptorSetStorageBuffers) + ")");
  }
}

PassLayout createPassLayout(VkDevice device, SparsePass pass) {
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (const PassBinding& b : passBindings(pass)) {
    bindings.push_back({b.binding, b.type, b.count, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  }
  PassLayout out;
  out.set = vk::createDescriptorSetLayout(device, bindings);
  static_assert(sizeof(gpu::CompactParams) == sizeof(gpu::FinalizeParams));
  const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::CompactParams)};
  out.pipeline = vk::createPipelineLayout(device, out.set.get(), push);
  return out;
}

void writePassSet(const GpuDevice& device, VkDescriptorSet set, SparsePass pass, const PassResources& resources) {
  std::vector<VkDescriptorBufferInfo> segments;
  std::vector<vk::DescriptorWrite> writes;
  for (const PassBinding& b : passBindings(pass)) {
    if (b.type == kTexels) {
      if (resources.texels[b.binding] == VK_NULL_HANDLE) throw Error("sparse evaluator: binding " + std::to_string(b.binding) + " has no view");
      writes.push_back({b.binding, b.type, {}, nullptr, {&resources.texels[b.binding], 1}});
    } else if (b.binding == SM_BINDING_DELTAS) {
      if (resources.segments.empty()) throw Error("sparse evaluator: no delta segments to bind");
      for (std::uint32_t s = 0; s < b.count; ++s) {
        segments.push_back(s < resources.segments.size() ? resources.segments[s] : resources.segments[0]);
      }
      writes.push_back({b.binding, b.type, segments});
    } else {
      if (resources.buffers[b.binding].buffer == VK_NULL_HANDLE) throw Error("sparse evaluator: binding " + std::to_string(b.binding) + " has no buffer");
      writes.push_back({b.binding, b.type, {&resources.buffers[b.binding], 1}});
    }
  }
  vk::writeDescriptors(device, set, writes);
}

void addPoolSizes(std::vector<VkDescriptorPoolSize>& sizes, SparsePass pass, std::uint32_t sets) {
  for (const PassBinding& b : passBindings(pass)) {
    auto found = std::find_if(sizes.begin(), sizes.end(), [&](const VkDescriptorPoolSize& s) { return s.type == b.type; });
    if (found == sizes.end()) found = sizes.insert(sizes.end(), {b.type, 0});
    found->descriptorCount += b.count * sets;
  }
}

}  // namespace sparsemorph
