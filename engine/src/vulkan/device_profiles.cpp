// The device profiles (device_info.h): each presents the real device as a common device of its
// kind reports itself. The numbers are facts from public device reports, as kept in the Khronos
// Vulkan-Profiles repository (profiles/LunarG/..., vulkan.gpuinfo.org exports) and the Vulkan 1.3
// spec's "Required Limits" table; docs/devices.md names each source. Memory layouts follow what
// such devices report (a discrete GPU without resizable BAR: a large device-only heap, a 256 MiB
// device-local host-visible heap, system memory coherent and cached).
#include <algorithm>

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"

namespace sparsemorph {
namespace {

using Limits = VkPhysicalDeviceLimits;
struct Count {
  std::uint32_t Limits::*field;
  std::uint32_t value;
};
struct Alignment {
  VkDeviceSize Limits::*field;
  VkDeviceSize value;
};
struct Heap {
  VkDeviceSize bytes;  // 0: the real device's heap size
  VkMemoryHeapFlags flags;
};
struct Type {
  VkMemoryPropertyFlags flags;
  std::uint32_t heap;
};

struct Profile {
  const char* name;
  const char* copies;
  VkPhysicalDeviceType type;
  std::vector<Count> counts;
  std::vector<Alignment> alignments;
  std::uint32_t groupCount[3];
  std::uint32_t groupSize[3];
  std::uint32_t imageDimension2D;
  VkSampleCountFlags samples;
  bool timestampComputeAndGraphics;
  std::uint32_t timestampValidBits;
  VkDeviceSize maxAllocation;
  DeviceFeatures features;
  std::uint32_t subgroupSize;
  VkSubgroupFeatureFlags subgroupOps;
  std::vector<Heap> heaps;
  std::vector<Type> types;
  bool mandatoryFormatsOnly;
};

constexpr VkMemoryPropertyFlags DL = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
constexpr VkMemoryPropertyFlags HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
constexpr VkMemoryPropertyFlags HC = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
constexpr VkMemoryPropertyFlags CACHED = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
constexpr VkMemoryHeapFlags HEAP_DL = VK_MEMORY_HEAP_DEVICE_LOCAL_BIT;
constexpr VkDeviceSize MiB = 1024ull * 1024;
constexpr VkDeviceSize GiB = 1024 * MiB;
constexpr VkSubgroupFeatureFlags kBasic = VK_SUBGROUP_FEATURE_BASIC_BIT;
constexpr VkSubgroupFeatureFlags kArithmetic =
    VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT |
    VK_SUBGROUP_FEATURE_BALLOT_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT |
    VK_SUBGROUP_FEATURE_CLUSTERED_BIT | VK_SUBGROUP_FEATURE_QUAD_BIT;
constexpr VkSampleCountFlags kSamples1248 =
    VK_SAMPLE_COUNT_1_BIT | VK_SAMPLE_COUNT_2_BIT | VK_SAMPLE_COUNT_4_BIT | VK_SAMPLE_COUNT_8_BIT;

// Counts and ranges of the spec's required limits (Vulkan 1.3, "Required Limits"), which the
// Android Baseline 2022 profile guarantees as they are.
std::vector<Count> minimumCounts() {
  return {{&Limits::maxImageDimension2D, 4096},
          {&Limits::maxTexelBufferElements, 65536},
          {&Limits::maxUniformBufferRange, 16384},
          {&Limits::maxStorageBufferRange, 1u << 27},
          {&Limits::maxPushConstantsSize, 128},
          {&Limits::maxMemoryAllocationCount, 4096},
          {&Limits::maxSamplerAllocationCount, 4000},
          {&Limits::maxBoundDescriptorSets, 4},
          {&Limits::maxPerStageDescriptorSamplers, 16},
          {&Limits::maxPerStageDescriptorUniformBuffers, 12},
          {&Limits::maxPerStageDescriptorStorageBuffers, 4},
          {&Limits::maxPerStageDescriptorSampledImages, 16},
          {&Limits::maxPerStageDescriptorStorageImages, 4},
          {&Limits::maxPerStageResources, 128},
          {&Limits::maxDescriptorSetSamplers, 96},
          {&Limits::maxDescriptorSetUniformBuffers, 72},
          {&Limits::maxDescriptorSetUniformBuffersDynamic, 8},
          {&Limits::maxDescriptorSetStorageBuffers, 24},
          {&Limits::maxDescriptorSetStorageBuffersDynamic, 4},
          {&Limits::maxDescriptorSetSampledImages, 96},
          {&Limits::maxVertexInputAttributes, 16},
          {&Limits::maxVertexInputBindings, 16},
          {&Limits::maxVertexInputAttributeOffset, 2047},
          {&Limits::maxVertexInputBindingStride, 2048},
          {&Limits::maxVertexOutputComponents, 64},
          {&Limits::maxFragmentInputComponents, 64},
          {&Limits::maxComputeSharedMemorySize, 16384},
          {&Limits::maxComputeWorkGroupInvocations, 128},
          {&Limits::maxDrawIndirectCount, 1},
          {&Limits::maxFramebufferWidth, 4096},
          {&Limits::maxFramebufferHeight, 4096},
          {&Limits::maxColorAttachments, 4}};
}

// RTX 4070 (driver 551.61), RX 5700 (2.0.353), UHD Graphics 620 (0.404.2125): their reports' counts.
std::vector<Count> nvidiaCounts() {
  return {{&Limits::maxImageDimension2D, 32768},     {&Limits::maxUniformBufferRange, 65536},
                               {&Limits::maxPushConstantsSize, 256},      {&Limits::maxMemoryAllocationCount, 4096},
                               {&Limits::maxBoundDescriptorSets, 32},     {&Limits::maxVertexInputAttributes, 32},
                               {&Limits::maxVertexInputBindings, 32},     {&Limits::maxComputeWorkGroupInvocations, 1024},
                               {&Limits::maxComputeSharedMemorySize, 49152}};
}

std::vector<Count> amdCounts() {
  return {{&Limits::maxImageDimension2D, 16384},         {&Limits::maxPushConstantsSize, 256},
                            {&Limits::maxBoundDescriptorSets, 32},         {&Limits::maxVertexInputAttributes, 64},
                            {&Limits::maxVertexInputBindings, 32},         {&Limits::maxComputeWorkGroupInvocations, 1024},
                            {&Limits::maxComputeSharedMemorySize, 32768}};
}

std::vector<Count> intelCounts() {
  return {{&Limits::maxImageDimension2D, 16384},
                              {&Limits::maxPushConstantsSize, 256},
                              {&Limits::maxPerStageDescriptorStorageBuffers, 200},
                              {&Limits::maxPerStageDescriptorSampledImages, 200},
                              {&Limits::maxPerStageResources, 200},
                              {&Limits::maxDescriptorSetStorageBuffers, 1800},
                              {&Limits::maxBoundDescriptorSets, 32},
                              {&Limits::maxVertexInputAttributes, 32},
                              {&Limits::maxVertexInputBindings, 32},
                              {&Limits::maxVertexInputBindingStride, 4095},
                              {&Limits::maxComputeSharedMemorySize, 32768},
                              {&Limits::maxMemoryAllocationCount, 1509031}};
}

// Apple M1 through MoltenVK 0.2.2209, macOS 26.5.1 (gpuinfo report): its counts.
std::vector<Count> appleCounts() {
  return {{&Limits::maxImageDimension2D, 16384},
          {&Limits::maxPushConstantsSize, 4096},
          {&Limits::maxBoundDescriptorSets, 8},
          {&Limits::maxPerStageDescriptorUniformBuffers, 31},
          {&Limits::maxPerStageDescriptorStorageBuffers, 31},
          {&Limits::maxPerStageDescriptorSampledImages, 256},
          {&Limits::maxPerStageResources, 287},
          {&Limits::maxDescriptorSetStorageBuffers, 155},
          {&Limits::maxVertexInputAttributes, 31},
          {&Limits::maxVertexInputBindings, 31},
          {&Limits::maxComputeSharedMemorySize, 32768},
          {&Limits::maxComputeWorkGroupInvocations, 1024}};
}

std::vector<Profile> profiles() {
  const std::vector<Alignment> strictest = {{&Limits::minUniformBufferOffsetAlignment, 256},
                                            {&Limits::minStorageBufferOffsetAlignment, 256},
                                            {&Limits::minTexelBufferOffsetAlignment, 256},
                                            {&Limits::nonCoherentAtomSize, 256},
                                            {&Limits::bufferImageGranularity, 131072},
                                            {&Limits::optimalBufferCopyOffsetAlignment, 256}};
  std::vector<Alignment> mobileAlignments = strictest;
  mobileAlignments[3] = {&Limits::nonCoherentAtomSize, 64};
  mobileAlignments[4] = {&Limits::bufferImageGranularity, 4096};
  const DeviceFeatures all{.shaderInt64 = true,
                           .storageBufferArrayDynamicIndexing = true,
                           .shaderBufferInt64Atomics = true,
                           .subgroupArithmetic = true,
                           .dynamicRendering = true,
                           .fillModeNonSolid = true,
                           .subgroupSizeControl = true,
                           .computeFullSubgroups = true};
  DeviceFeatures noInt64Atomics = all;
  noInt64Atomics.shaderBufferInt64Atomics = false;
  // What the spec makes required in Vulkan 1.3: dynamicRendering and dynamic indexing of storage
  // buffer arrays; no 64-bit integers, no subgroup arithmetic, no wireframe.
  // subgroupSizeControl and computeFullSubgroups are required in 1.3 too.
  const DeviceFeatures required{.storageBufferArrayDynamicIndexing = true,
                                .dynamicRendering = true,
                                .subgroupSizeControl = true,
                                .computeFullSubgroups = true};
  DeviceFeatures mobile = required;
  mobile.subgroupArithmetic = true;
  // A discrete GPU without resizable BAR (vendor heap order: device, system, then the BAR window).
  const std::vector<Heap> discreteHeaps = {{12 * GiB, HEAP_DL}, {0, 0}, {256 * MiB, HEAP_DL}};
  const std::vector<Type> discreteTypes = {{DL, 0}, {HV | HC, 1}, {HV | HC | CACHED, 1}, {DL | HV | HC, 2}};
  const std::vector<Count> nvidia = nvidiaCounts(), amd = amdCounts(), intel = intelCounts();
  std::vector<Count> android = minimumCounts();
  android.push_back({&Limits::maxPerStageResources, 44});
  android.push_back({&Limits::maxDescriptorSetUniformBuffers, 36});
  android.push_back({&Limits::maxDescriptorSetSampledImages, 48});
  return {
      {"vulkan-minimum", "the Vulkan 1.3 spec's required limits (VP_LUNARG_minimum_requirements)",
       VK_PHYSICAL_DEVICE_TYPE_OTHER, minimumCounts(), strictest, {65535, 65535, 65535}, {128, 128, 64}, 4096,
       VK_SAMPLE_COUNT_1_BIT | VK_SAMPLE_COUNT_4_BIT, false, 0, 1 * GiB, required, 1, kBasic,
       {{0, HEAP_DL}, {0, 0}}, {{DL, 0}, {HV | HC, 1}}, true},
      {"nvidia-like", "NVIDIA GeForce RTX 4070, driver 551.61, Windows 11 (gpuinfo report), without resizable BAR",
       VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, nvidia,
       {{&Limits::minUniformBufferOffsetAlignment, 64}, {&Limits::minStorageBufferOffsetAlignment, 16},
        {&Limits::minTexelBufferOffsetAlignment, 16}, {&Limits::nonCoherentAtomSize, 64},
        {&Limits::bufferImageGranularity, 1024}},
       {2147483647u, 65535, 65535}, {1024, 1024, 64}, 32768, kSamples1248, true, 64, 4292870144ull, all, 32,
       kArithmetic | VK_SUBGROUP_FEATURE_PARTITIONED_BIT_NV, discreteHeaps, discreteTypes, false},
      {"amd-like", "AMD Radeon RX 5700, driver 2.0.353, Windows 10 (gpuinfo report), without resizable BAR",
       VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, amd,
       {{&Limits::minUniformBufferOffsetAlignment, 16}, {&Limits::minStorageBufferOffsetAlignment, 4},
        {&Limits::minTexelBufferOffsetAlignment, 4}, {&Limits::nonCoherentAtomSize, 128}},
       {4294967295u, 65535, 65535}, {1024, 1024, 1024}, 16384, kSamples1248, true, 64, 2 * GiB, all, 64, kArithmetic,
       {{8 * GiB, HEAP_DL}, {0, 0}, {256 * MiB, HEAP_DL}}, {{DL, 0}, {HV | HC, 1}, {DL | HV | HC, 2}, {HV | HC | CACHED, 1}},
       false},
      {"intel-like", "Intel UHD Graphics 620, driver 0.404.2125, Windows 10 (gpuinfo report): integrated, one heap",
       VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, intel,
       {{&Limits::minUniformBufferOffsetAlignment, 64}, {&Limits::minStorageBufferOffsetAlignment, 64},
        {&Limits::minTexelBufferOffsetAlignment, 64}, {&Limits::optimalBufferCopyOffsetAlignment, 64}},
       {65536, 65536, 65536}, {1024, 1024, 64}, 16384, kSamples1248 | VK_SAMPLE_COUNT_16_BIT, true, 36, 6046775296ull,
       noInt64Atomics, 32, kArithmetic, {{0, HEAP_DL}}, {{DL, 0}, {DL | HV | HC, 0}, {DL | HV | HC | CACHED, 0}}, false},
      {"apple-like",
       "Apple M1 through MoltenVK 0.2.2209, macOS 26.5.1 (gpuinfo report): no 64-bit atomics, subgroups of 32; "
       "unified memory (the report lists no heaps: one device-local heap, as Apple silicon has)",
       VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, appleCounts(),
       {{&Limits::minUniformBufferOffsetAlignment, 16}, {&Limits::minStorageBufferOffsetAlignment, 16},
        {&Limits::minTexelBufferOffsetAlignment, 16}, {&Limits::nonCoherentAtomSize, 16}},
       {1073741824u, 1073741824u, 1073741824u}, {1024, 1024, 1024}, 16384,
       VK_SAMPLE_COUNT_1_BIT | VK_SAMPLE_COUNT_2_BIT | VK_SAMPLE_COUNT_4_BIT, true, 64, 4 * GiB, noInt64Atomics, 32,
       kArithmetic, {{0, HEAP_DL}}, {{DL, 0}, {DL | HV | HC, 0}, {DL | HV | HC | CACHED, 0}}, false},
      {"mobile-like",
       "the Android Baseline 2022 profile (what Android devices of 2022 guarantee) at Vulkan 1.3, subgroups of 16 "
       "(Arm Mali-G78), unified memory with a cached type that is not coherent",
       VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, android, mobileAlignments, {65535, 65535, 65535}, {128, 128, 64}, 4096,
       VK_SAMPLE_COUNT_1_BIT | VK_SAMPLE_COUNT_4_BIT, false, 0, 1 * GiB, mobile, 16, kArithmetic, {{0, HEAP_DL}},
       {{DL, 0}, {DL | HV | HC, 0}, {DL | HV | CACHED, 0}}, true},
  };
}

void present(DeviceInfo& out, const Profile& p) {
  Limits& l = out.properties.limits;
  for (const Count& c : p.counts) l.*c.field = std::min(l.*c.field, c.value);
  for (const Alignment& a : p.alignments) l.*a.field = std::max(l.*a.field, a.value);
  for (int i = 0; i < 3; ++i) {
    l.maxComputeWorkGroupCount[i] = std::min(l.maxComputeWorkGroupCount[i], p.groupCount[i]);
    l.maxComputeWorkGroupSize[i] = std::min(l.maxComputeWorkGroupSize[i], p.groupSize[i]);
  }
  l.maxImageDimension2D = std::min(l.maxImageDimension2D, p.imageDimension2D);
  l.maxViewportDimensions[0] = std::min(l.maxViewportDimensions[0], l.maxImageDimension2D);
  l.maxViewportDimensions[1] = std::min(l.maxViewportDimensions[1], l.maxImageDimension2D);
  l.framebufferColorSampleCounts &= p.samples;
  l.framebufferDepthSampleCounts &= p.samples;
  l.sampledImageColorSampleCounts &= p.samples;
  l.sampledImageDepthSampleCounts &= p.samples;
  l.timestampComputeAndGraphics = l.timestampComputeAndGraphics && p.timestampComputeAndGraphics;
  for (VkQueueFamilyProperties& f : out.queueFamilies) {
    f.timestampValidBits = std::min(f.timestampValidBits, p.timestampValidBits);
  }
  out.maxMemoryAllocationSize = std::min(out.maxMemoryAllocationSize, p.maxAllocation);
  for (bool DeviceFeatures::*f : {&DeviceFeatures::shaderInt64, &DeviceFeatures::storageBufferArrayDynamicIndexing,
                                  &DeviceFeatures::shaderBufferInt64Atomics, &DeviceFeatures::subgroupArithmetic,
                                  &DeviceFeatures::dynamicRendering, &DeviceFeatures::fillModeNonSolid,
                                  &DeviceFeatures::subgroupSizeControl, &DeviceFeatures::computeFullSubgroups}) {
    out.supported.*f = out.supported.*f && p.features.*f;
  }
  // The size the profile's device reports; shaders still run as wide as the real device does (the
  // sparse passes specialize for this size, ask for it only where the real device runs it, and
  // decode in chunks where a subgroup is narrower: computeSubgroupSize()).
  out.subgroup.subgroupSize = p.subgroupSize;
  out.subgroup.supportedOperations &= p.subgroupOps;
  out.properties.deviceType = p.type;
  // Memory: the profile's heaps and types, every type backed by the real type that has all the
  // flags (lavapipe's one type has them all).
  const VkPhysicalDeviceMemoryProperties real = out.memory;
  VkPhysicalDeviceMemoryProperties pretended{};
  pretended.memoryHeapCount = static_cast<std::uint32_t>(p.heaps.size());
  for (std::size_t h = 0; h < p.heaps.size(); ++h) {
    const VkDeviceSize realSize = real.memoryHeaps[0].size;
    pretended.memoryHeaps[h] = {p.heaps[h].bytes ? std::min(p.heaps[h].bytes, realSize) : realSize, p.heaps[h].flags};
  }
  pretended.memoryTypeCount = static_cast<std::uint32_t>(p.types.size());
  for (std::size_t t = 0; t < p.types.size(); ++t) {
    pretended.memoryTypes[t] = {p.types[t].flags, p.types[t].heap};
    std::uint32_t backing = UINT32_MAX;
    for (std::uint32_t r = 0; r < real.memoryTypeCount && backing == UINT32_MAX; ++r) {
      if ((real.memoryTypes[r].propertyFlags & p.types[t].flags) == p.types[t].flags) backing = r;
    }
    if (backing == UINT32_MAX) {
      throw Error(std::string("the device profile ") + p.name + " needs a memory type the device '" +
                  out.properties.deviceName + "' lacks");
    }
    out.realMemoryType[t] = backing;
  }
  out.memory = pretended;
  out.mandatoryFormatsOnly = p.mandatoryFormatsOnly;
  out.profile = p.name;
  out.copies = p.copies;
  out.usage = std::make_shared<ProfileUsage>();
}

}  // namespace

std::vector<std::string> deviceProfileNames() {
  std::vector<std::string> names;
  for (const Profile& p : profiles()) names.emplace_back(p.name);
  return names;
}

DeviceInfo applyDeviceProfile(const DeviceInfo& real, const std::string& name) {
  std::string known;
  for (const Profile& p : profiles()) {
    if (p.name == name) {
      DeviceInfo out = real;
      present(out, p);
      return out;
    }
    known += (known.empty() ? "" : ", ") + std::string(p.name);
  }
  throw RequestError("unknown device profile '" + name + "' (SPARSEMORPH_DEVICE_PROFILE): the profiles are " + known);
}

}  // namespace sparsemorph
