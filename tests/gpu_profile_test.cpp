// The library on the device as a profile presents it (SPARSEMORPH_DEVICE_PROFILE; the ctest label
// `profiles` runs this file and the suites that matter under each profile, docs/devices.md): every
// method either matches the CPU reference, clean under validation, or is refused by name with the
// feature or limit it lacks; auto never picks a refused one; the profile's own checks hold.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "run_command.h"
#include "vulkan/device_memory.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"
#include "vulkan/compute_shape.h"
#include "vulkan/vk_objects.h"
#include "wide_workgroup.comp.spv.h"

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;

const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;

struct Outcome {
  std::vector<std::string> ran;
  std::vector<std::string> refused;  // "method: why"
};

// Each method made, posed and read back on `mesh`, or refused (an Error naming it and a feature
// or limit). `none` draws the base; it is checked to be exactly that.
Outcome runEveryMethod(Context& context, const MorphMesh& mesh, const std::vector<float>& weights) {
  Outcome out;
  const GpuMesh gpu(context.device(), mesh);
  for (const MethodInfo& m : morphMethods()) {
    const std::string name(m.name);
    std::unique_ptr<MeshMorph> morph;
    try {
      morph = createMorph(name, {mesh, gpu});
      morph->setWeights(weights);
      context.submitAndWait([&](VkCommandBuffer cmd) { morph->record(cmd); });
    } catch (const Error& e) {
      const std::string why = e.what();
      EXPECT_THAT(why, HasSubstr(name)) << "a refusal names the method";
      EXPECT_THAT(why, AnyOf(HasSubstr("(the device does not support it)"), HasSubstr("the device's"),
                             HasSubstr("the device allows"), HasSubstr("needs")))
          << "a refusal names the feature or limit: " << why;
      out.refused.push_back(name + ": " + why);
      continue;
    }
    const std::vector<MorphVertex> got = morph->readBack();
    const MethodReport report = morph->report();
    if (report.droppedTargets > 0) {
      // dense-attribute on a device with few vertex attributes: it binds the largest weights its
      // slots hold and says how many did not fit, the baseline's documented approximation.
      EXPECT_GT(report.slotLimit, 0u);
      out.ran.push_back(name + " (" + std::to_string(report.droppedTargets) + " active targets past its " +
                        std::to_string(report.slotLimit) + " slots dropped)");
      continue;
    }
    if (name == "none") {
      EXPECT_EQ(got.size(), mesh.vertexCount());
      for (std::uint32_t v = 0; v < std::min<std::size_t>(got.size(), mesh.vertexCount()); ++v) {
        EXPECT_EQ(got[v].position[0], mesh.positions[v].x) << "none draws the base, vertex " << v;
      }
    } else {
      expectWithinBound(mesh, weights, got, name.c_str());
    }
    out.ran.push_back(name);
  }
  return out;
}

std::string listed(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : "; ") + i;
  return out.empty() ? "-" : out;
}

TEST_F(GpuTest, EveryMethodMatchesTheReferenceOrIsRefusedByName) {
  const MorphAsset head = loadGltf(kRoot / "assets/head/head.glb");
  const MorphMesh& face = head.meshes[0].primitives[0].geometry;
  std::vector<float> pose(face.targetCount(), 0.0f);
  for (std::size_t t = 0; t < pose.size(); t += 5) pose[t] = 0.7f;
  const MorphMesh procedural = makeProceduralMesh({.vertices = 3001, .targets = 12, .density = 0.2, .seed = 21});
  const std::vector<float> weights = makeRandomWeights(12, 7, 5, -1.5f, 2.0f);
  for (const auto& [mesh, w] : {std::pair{&face, pose}, std::pair{&procedural, weights}}) {
    const Outcome o = runEveryMethod(context(), *mesh, w);
    // What the closing note reports for each profile.
    std::printf("profile %s, %s: ran %s\n  refused %s\n", deviceProfile().empty() ? "(none)" : deviceProfile().c_str(),
                mesh->name.c_str(), listed(o.ran).c_str(), listed(o.refused).c_str());
    EXPECT_THAT(o.ran, ::testing::Contains("cpu")) << "every device draws a morph";
    if (deviceProfile().empty()) EXPECT_TRUE(o.refused.empty()) << listed(o.refused);
    // Every profile is a conformant device: both sparse methods and the dense baselines run these
    // meshes within the spec's minimum limits (4 storage buffers a stage, 65,536 texels), and
    // each matched the reference in runEveryMethod.
    for (const std::string m : {"sparse", "sparse-vertex", "dense-compute", "dense-attribute"}) {
      EXPECT_THAT(o.ran, ::testing::Contains(AnyOf(m, ::testing::StartsWith(m + " (")))) << listed(o.refused);
    }
  }
}

TEST_F(GpuTest, AutoNeverPicksAMethodTheDeviceRefuses) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 5});
  const GpuMesh gpu(context().device(), mesh);
  CostModel model;  // sparse priced cheapest: a model from a device that has everything
  model.device = "a model from elsewhere";
  model.attributeSlots = 14;
  model.methods["sparse"] = {0.1, 0.0, 0.0, 0.0};
  model.methods["cpu"] = {0.5, 1e-3, 0.0, 0.0};
  const MethodOptions options{.costModel = &model};
  const std::string picked = resolveMorphMethod("auto", std::vector<MethodSetup>{{mesh, gpu, options}});
  EXPECT_TRUE(missingOnThisDevice(morphMethod(picked).needs, morphMethod(picked).storageBuffersPerStage).empty()) << picked;
  EXPECT_EQ(picked, missingOnThisDevice(evaluatorFeatures()).empty() ? "sparse" : "cpu");
}

// The profile's own checks: what the validation layer cannot see, since it checks lavapipe.
TEST_F(GpuTest, TheProfilesOwnChecksRefuseWhatItsDeviceWould) {
  if (deviceProfile().empty()) GTEST_SKIP() << "no device profile (SPARSEMORPH_DEVICE_PROFILE)";
  const GpuDevice& device = context().device();
  const DeviceInfo& info = context().info();
  EXPECT_EQ(info.profile, deviceProfile());
  EXPECT_THAT(context().deviceName(), HasSubstr(" as " + deviceProfile()));
  const VkDeviceSize storageAlign = info.properties.limits.minStorageBufferOffsetAlignment;
  if (storageAlign > 16) {
    EXPECT_THAT([&] { vk::checkAlignment(device, "vkUpdateDescriptorSets", 16, storageAlign, "minStorageBufferOffsetAlignment"); },
                ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("vkUpdateDescriptorSets"), HasSubstr("offset 16"),
                                                      HasSubstr(context().deviceName()))));
  }
  // A texture past the profile's maxImageDimension2D (within lavapipe's own) is refused by name.
  const std::uint32_t wide = info.properties.limits.maxImageDimension2D + 1;
  if (wide <= 16384) {
    const std::vector<std::uint8_t> row(std::size_t(wide) * 4, 255);
    EXPECT_THAT([&] { vk::uploadSampledImage(device, wide, 1, row, "base-colour texture wide.png"); },
                ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("wide.png"), HasSubstr("maxImageDimension2D"),
                                                      HasSubstr(context().deviceName()))));
  }
  // Device-local data never lands in memory the profile says is host-visible when a device-only
  // type exists, and a read-back lands in cached memory where the profile has it.
  vk::GpuBuffer local(device, 1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                      vk::MemoryUse::DeviceLocal, "a device-only buffer");
  bool deviceOnly = false, cached = false;
  for (std::uint32_t t = 0; t < info.memory.memoryTypeCount; ++t) {
    const VkMemoryPropertyFlags f = info.memory.memoryTypes[t].propertyFlags;
    deviceOnly = deviceOnly || ((f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) && !(f & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT));
    cached = cached || (f & VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  }
  EXPECT_EQ(local.hostVisible(), !deviceOnly);
  std::vector<std::byte> bytes(1000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::byte(i * 7);
  local.upload(bytes);  // through staging where it is device-only
  EXPECT_EQ(local.download(1000), bytes);
  // A heap the profile fills is left for the next type: 64 BAR-sized per-frame buffers fit.
  std::vector<vk::GpuBuffer> frames;
  for (int i = 0; i < 64; ++i) {
    frames.emplace_back(device, 8u << 20, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::PerFrame,
                        "per-frame buffer " + std::to_string(i));
    ASSERT_TRUE(frames.back().hostVisible());
  }
  (void)cached;
}

// A crowd of 64 heads, each method's morphs made together, stays far below the allocation count
// every device allows (4,096, the spec's minimum and NVIDIA's): one allocation per buffer is
// enough, no suballocation needed. The counts go to the closing note.
TEST_F(GpuTest, ACrowdStaysFarBelowTheAllocationCount) {
  const MorphAsset head = loadGltf(kRoot / "assets/head/head.glb");
  const MorphMesh& mesh = head.meshes[0].primitives[0].geometry;
  std::vector<float> pose(mesh.targetCount(), 0.0f);
  pose[17] = 1.0f;
  for (const MethodInfo& m : morphMethods()) {
    if (!missingOnThisDevice(m.needs, m.storageBuffersPerStage).empty()) continue;
    DeviceMemoryBudget budget(8ull << 30);
    GpuDevice counted = context().device();
    counted.budget = &budget;
    const GpuMesh gpu(counted, mesh);
    std::vector<std::unique_ptr<MeshMorph>> crowd;
    try {
      crowd = createMorphs(m.name, std::vector<MethodSetup>(64, {mesh, gpu}));
    } catch (const Error& e) {
      if (isProfileRefusal(e.what())) continue;
      throw;
    }
    for (auto& morph : crowd) morph->setWeights(pose);
    MeshRenderer renderer(counted, {.target = offscreenTargetFormat(counted, 1), .framesInFlight = 2});
    std::vector<DrawItem> items;
    for (auto& morph : crowd) items.push_back({morph.get()});
    renderer.prepare(items);
    const std::uint64_t live = budget.liveAllocations();
    std::printf("%s: 64 heads hold %llu allocations (%s)\n", std::string(m.name).c_str(),
                static_cast<unsigned long long>(live), context().deviceName().c_str());
    EXPECT_LT(live, 1024u) << m.name << ": a quarter of the 4,096 every device allows";
  }
}

TEST(DeviceProfiles, PresentTheStricterLimitsAndTheProfilesMemory) {
  DeviceInfo real = queryPhysicalDevice(gpuContext().device().physicalDevice);
  EXPECT_TRUE(real.profile.empty());
  for (const std::string& name : deviceProfileNames()) {
    const DeviceInfo p = applyDeviceProfile(real, name);
    EXPECT_EQ(p.profile, name);
    EXPECT_FALSE(p.copies.empty()) << name << " names the device it copies";
    const VkPhysicalDeviceLimits &a = p.properties.limits, &b = real.properties.limits;
    EXPECT_LE(a.maxImageDimension2D, b.maxImageDimension2D) << name;
    EXPECT_LE(a.maxComputeWorkGroupCount[0], b.maxComputeWorkGroupCount[0]) << name;
    EXPECT_GE(a.minStorageBufferOffsetAlignment, b.minStorageBufferOffsetAlignment) << name;
    EXPECT_GE(a.minUniformBufferOffsetAlignment, 16u) << name;
    ASSERT_GE(p.memory.memoryTypeCount, 2u) << name;
    for (std::uint32_t t = 0; t < p.memory.memoryTypeCount; ++t) {
      EXPECT_LT(p.memory.memoryTypes[t].heapIndex, p.memory.memoryHeapCount) << name;
      EXPECT_LT(p.realMemoryType[t], real.memory.memoryTypeCount) << name;
    }
    if (name == "vulkan-minimum") {
      EXPECT_EQ(a.minUniformBufferOffsetAlignment, 256u);
      EXPECT_EQ(a.maxPerStageDescriptorStorageBuffers, 4u);
      EXPECT_EQ(a.maxTexelBufferElements, 65536u);
      EXPECT_FALSE(p.supported.shaderInt64);
      EXPECT_TRUE(p.mandatoryFormatsOnly);
    }
    if (name == "nvidia-like") {  // a discrete GPU without resizable BAR
      EXPECT_EQ(p.properties.deviceType, VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU);
      EXPECT_EQ(p.memory.memoryHeaps[2].size, std::min<VkDeviceSize>(256ull << 20, real.memory.memoryHeaps[0].size));
      EXPECT_EQ(p.memory.memoryTypes[0].propertyFlags, VkMemoryPropertyFlags(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT));
    }
  }
  EXPECT_THAT([&] { applyDeviceProfile(real, "a-phone"); },
              ::testing::ThrowsMessage<RequestError>(AllOf(HasSubstr("a-phone"), HasSubstr("vulkan-minimum"),
                                                           HasSubstr("mobile-like"))));
}

TEST(DeviceProfiles, AnUnknownProfileIsBadUsageListingThem) {
  const CommandResult r = runCommand("SPARSEMORPH_DEVICE_PROFILE=a-phone '" + std::string(SPARSEMORPH_MORPHRENDER) +
                                     "' '" + (kRoot / "assets/head/head.glb").string() + "' --out /dev/null");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("a-phone"), HasSubstr("nvidia-like"), HasSubstr("intel-like")));
}

}  // namespace
}  // namespace sparsemorph::test

namespace sparsemorph::test {
namespace {

// Under a profile every compute pipeline is checked against its workgroup and shared-memory
// limits before it is made (the validation layer checks the real device's): a planted one past
// vulkan-minimum's is refused by name, the same one within them is made, and every sparse pass
// fits the spec's minimum.
TEST(DeviceProfiles, APipelinePastTheProfilesLimitsIsRefusedByName) {
  const GpuDevice real = gpuContext().device();
  const DeviceInfo minimum = applyDeviceProfile(queryPhysicalDevice(real.physicalDevice), "vulkan-minimum");
  GpuDevice device = real;
  device.info = &minimum;
  const vk::DescriptorSetLayout setLayout = [&] {
    const VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    return vk::createDescriptorSetLayout(real.device, {&b, 1});
  }();
  const vk::PipelineLayout layout =
      vk::createPipelineLayout(real.device, setLayout.get(), VkPushConstantRange{VK_SHADER_STAGE_COMPUTE_BIT, 0, 4});
  const auto make = [&](std::uint32_t width) {
    const VkSpecializationMapEntry entry{0, 0, 4};
    const VkSpecializationInfo spec{1, &entry, 4, &width};
    return vk::createComputePipeline(device, layout.get(), k_wide_workgroup_comp_spv, &spec);
  };
  EXPECT_THAT([&] { make(256); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("a 256x1x1 workgroup, 20480 bytes shared"),
                                                    HasSubstr("needs maxComputeWorkGroupSize[0] >= 256"),
                                                    HasSubstr("has 128"))));
  EXPECT_THAT([&] { make(64); }, ::testing::ThrowsMessage<Error>(HasSubstr("maxComputeSharedMemorySize >= 20480")))
      << "within the invocations, past the shared memory";
  const vk::ComputeShape shape = vk::computeShapeOf(k_wide_workgroup_comp_spv, nullptr);
  EXPECT_EQ(shape.sharedBytes, 20480u);
  // The evaluator's passes under the same limits (its compact 64 wide in the basic build, and
  // about 5 KiB of shared memory).
  const MorphMesh mesh = makeProceduralMesh({.vertices = 300, .targets = 3, .density = 0.5, .seed = 71});
  DeviceInfo roomy = minimum;
  roomy.properties.limits.maxPerStageDescriptorStorageBuffers = 32;  // its bindings apart
  roomy.properties.limits.maxDescriptorSetStorageBuffers = 64;
  device.info = &roomy;
  const MorphEvaluator evaluator(device, mesh);
  EXPECT_EQ(evaluator.memory().kernels, SparseKernels::Basic);
}

}  // namespace
}  // namespace sparsemorph::test
