// The test harness itself: validation messages are counted (so GPU tests can fail on them), and
// VK_CHECK names the call, the place and the result.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gpu_test_support.h"
#include "out_of_bounds.comp.spv.h"
#include "temp_dir.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(ValidationHarness, CountsAnErrorTheLayerReports) {
  Context& context = gpuContext();
  ASSERT_TRUE(context.validationEnabled());
  context.clearValidationMessages();
  // A buffer of size 0 breaks VUID-VkBufferCreateInfo-size-00912.
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = 0;
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  if (vkCreateBuffer(context.device().device, &info, nullptr, &buffer) == VK_SUCCESS && buffer) {
    vkDestroyBuffer(context.device().device, buffer, nullptr);
  }
  EXPECT_GE(context.validationErrors(), 1u);
  bool named = false;
  for (const auto& m : context.validationMessages()) named = named || m.find("00912") != std::string::npos;
  EXPECT_TRUE(named);
  context.clearValidationMessages();
  EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(ValidationHarness, SynchronizationValidationIsOn) {
  Context& context = gpuContext();
  context.clearValidationMessages();
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = 256;
  info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateBuffer(context.device().device, &info, nullptr, &buffer), VK_SUCCESS);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(context.device().device, buffer, &req);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = static_cast<std::uint32_t>(__builtin_ctz(req.memoryTypeBits));
  VkDeviceMemory memory = VK_NULL_HANDLE;
  ASSERT_EQ(vkAllocateMemory(context.device().device, &alloc, nullptr, &memory), VK_SUCCESS);
  ASSERT_EQ(vkBindBufferMemory(context.device().device, buffer, memory, 0), VK_SUCCESS);
  // Two writes of the same bytes with no barrier between them: a write-after-write hazard.
  context.submitAndWait([&](VkCommandBuffer cmd) {
    vkCmdFillBuffer(cmd, buffer, 0, VK_WHOLE_SIZE, 1);
    vkCmdFillBuffer(cmd, buffer, 0, VK_WHOLE_SIZE, 2);
  });
  vkDestroyBuffer(context.device().device, buffer, nullptr);
  vkFreeMemory(context.device().device, memory, nullptr);
  bool hazard = false;
  for (const auto& m : context.validationMessages())
    hazard = hazard || m.find("WRITE_AFTER_WRITE") != std::string::npos;
  EXPECT_TRUE(hazard) << "synchronization validation did not report the hazard";
  context.clearValidationMessages();
}

TEST(VkCheck, NamesTheCallFileLineAndResult) {
  auto failing = [] { return VK_ERROR_OUT_OF_DEVICE_MEMORY; };
  try {
    VK_CHECK(failing());
    FAIL() << "VK_CHECK did not throw";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), AllOf(HasSubstr("failing()"), HasSubstr("VK_ERROR_OUT_OF_DEVICE_MEMORY"),
                                             HasSubstr("gpu_harness_test.cpp:")));
  }
}

TEST(DeviceChoice, UnknownDeviceNameListsTheDevices) {
  ContextOptions options;
  options.deviceName = "no such device";
  options.validation = Validation::Off;
  // A bad request (the tools exit 2 on it, Python raises ValueError), listing what there is.
  const std::string first = Context::listDevices().at(0).substr(0, 6);  // "0: llv", "0: Swi"
  EXPECT_THAT([&] { Context c(options); },
              ::testing::ThrowsMessage<RequestError>(AllOf(HasSubstr("no such device"), HasSubstr(first.substr(3)))));
  options.deviceName.clear();
  options.deviceIndex = 99;
  EXPECT_THAT([&] { Context c(options); },
              ::testing::ThrowsMessage<RequestError>(HasSubstr("device index 99 is out of range; devices:")));
}

TEST(DeviceChoice, ByIndexAndByName) {
  ContextOptions byIndex;
  byIndex.deviceIndex = 0;
  byIndex.validation = Validation::Off;
  Context a(byIndex);
  ContextOptions byName;
  byName.deviceName = a.deviceName().substr(0, 4);
  byName.validation = Validation::Off;
  Context b(byName);
  EXPECT_FALSE(a.deviceName().empty());
  EXPECT_TRUE(missingDeviceFeatures(a.device().physicalDevice).empty());
  EXPECT_FALSE(Context::listDevices().empty());
  // Names match ignoring case.
  ContextOptions upper;
  for (char c : a.deviceName().substr(0, 6)) upper.deviceName += char(std::toupper(static_cast<unsigned char>(c)));
  upper.validation = Validation::Off;
  EXPECT_THAT(Context(upper).deviceName(), HasSubstr(a.deviceName().substr(0, 6)));
}

// The pipeline cache is written to the cache directory when a Context goes and read by the next;
// a file that is not this device's cache is ignored with a warning, and the device works on.
TEST(PipelineCache, IsKeptBetweenRunsAndAForeignFileIsIgnored) {
  TempDir dir;
  const char* before = std::getenv("SPARSEMORPH_CACHE_DIR");
  const std::string saved = before ? before : "";
  setenv("SPARSEMORPH_CACHE_DIR", dir.path().c_str(), 1);
  const MorphMesh mesh = makeProceduralMesh({.vertices = 300, .targets = 2, .density = 0.5, .seed = 3});
  const auto drawWith = [&](Context& context) {
    const GpuMesh gpu(context.device(), mesh);
    const auto morph = createMorph("sparse-vertex", {mesh, gpu});
    MeshRenderer renderer(context.device(), {.target = offscreenTargetFormat(context.device(), 1)});
    const DrawItem item{morph.get()};
    renderer.prepare({&item, 1});
    return renderer.pipelineCount();
  };
  ContextOptions options;
  options.validation = Validation::On;
  options.printMessages = false;
  {
    Context first(options);
    EXPECT_THAT(first.pipelineCacheStatus(), HasSubstr("none yet"));
    EXPECT_GT(drawWith(first), 0u);
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    if (e.path().filename().string().rfind("pipeline-cache-", 0) == 0) files.push_back(e.path());
  }
  ASSERT_EQ(files.size(), 1u);
  // A header at least (lavapipe keeps no pipeline binaries in it; a GPU driver does).
  EXPECT_GE(std::filesystem::file_size(files[0]), sizeof(VkPipelineCacheHeaderVersionOne));
  {
    Context second(options);
    EXPECT_THAT(second.pipelineCacheStatus(), HasSubstr("loaded"));
    EXPECT_GT(drawWith(second), 0u);
    EXPECT_EQ(second.validationErrors(), 0u);
  }
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not a pipeline cache";
  {
    Context third(options);
    EXPECT_THAT(third.pipelineCacheStatus(), AllOf(HasSubstr("ignored"), HasSubstr("not a pipeline cache")));
    EXPECT_GT(drawWith(third), 0u);
    EXPECT_EQ(third.validationErrors(), 0u);
  }
  if (before) {
    setenv("SPARSEMORPH_CACHE_DIR", saved.c_str(), 1);
  } else {
    unsetenv("SPARSEMORPH_CACHE_DIR");
  }
}

// GPU-assisted validation on lavapipe reports a shader's read past a storage buffer's end (the
// planted read of tests/shaders/out_of_bounds.comp), and nothing for the same read in bounds: the
// mode .ci/run runs the GPU suite under once.
TEST(GpuAssistedValidation, ReportsAPlantedOutOfBoundsRead) {
  const auto messagesFor = [](std::uint32_t index) {
    ContextOptions options;
    options.validation = Validation::On;
    options.gpuAssistedValidation = true;
    options.printMessages = false;
    Context context(options);
    const GpuDevice& device = context.device();
    vk::GpuBuffer source(device, 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal, "source");
    vk::GpuBuffer destination(device, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal, "destination");
    const VkDescriptorSetLayoutBinding bindings[2] = {
        {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
    const vk::DescriptorSetLayout setLayout = vk::createDescriptorSetLayout(device.device, bindings);
    const vk::PipelineLayout layout =
        vk::createPipelineLayout(device.device, setLayout.get(), {VK_SHADER_STAGE_COMPUTE_BIT, 0, 4});
    const vk::Pipeline pipeline = vk::createComputePipeline(device, layout.get(), k_out_of_bounds_comp_spv);
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
    const vk::SingleDescriptorSet set = vk::allocateSingleSet(device.device, setLayout.get(), {&size, 1});
    const VkDescriptorBufferInfo infos[2] = {{source.get(), 0, VK_WHOLE_SIZE}, {destination.get(), 0, VK_WHOLE_SIZE}};
    const vk::DescriptorWrite writes[2] = {{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[0], 1}},
                                           {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[1], 1}}};
    vk::writeDescriptors(device, set.set, writes);
    context.submitAndWait([&](VkCommandBuffer cmd) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.get());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout.get(), 0, 1, &set.set, 0, nullptr);
      vkCmdPushConstants(cmd, layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &index);
      vkCmdDispatch(cmd, 1, 1, 1);
    });
    vkDeviceWaitIdle(device.device);
    // The layer's word that it checks no buffer device addresses on a device without shaderInt64
    // (SwiftShader) says what the layer cannot do there, not what the test did.
    std::vector<std::string> messages;
    for (const std::string& m : context.validationMessages()) {
      if (m.find("No buffer device address checking will be attempted") == std::string::npos) messages.push_back(m);
    }
    return messages;
  };
  EXPECT_TRUE(messagesFor(3).empty()) << "word 3 of 16 is in bounds";
  const std::vector<std::string> planted = messagesFor(1000);  // byte 4000 of a 64-byte buffer
  ASSERT_FALSE(planted.empty()) << "GPU-assisted validation reported nothing";
  std::string all;
  for (const std::string& m : planted) all += m + "\n";
  EXPECT_THAT(all, ::testing::ContainsRegex("[Oo]ut of bounds|OOB|out-of-bounds")) << all;
  std::printf("GPU-assisted validation reported: %s", all.c_str());
}

}  // namespace
}  // namespace sparsemorph::test
