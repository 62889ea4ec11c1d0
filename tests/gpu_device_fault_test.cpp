// Device memory running out at any allocation of the evaluator, the methods and the renderer:
// an Error naming what was being made and how big, nothing left allocated, and the library as
// usable afterwards as before. Provoked with a DeviceMemoryBudget that refuses the n-th
// allocation (as VK_ERROR_OUT_OF_DEVICE_MEMORY would), and with one too small for the asset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fault_injection.h"
#include "vulkan/gpu_buffer.h"
#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

// A small textured, morphed asset built in memory: one procedural primitive.
MorphAsset smallAsset() {
  MorphAsset asset;
  asset.source = "fault.test";
  AssetMesh mesh;
  AssetPrimitive prim;
  prim.geometry = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 41});
  prim.geometry.name = "fault.test: mesh 0 primitive 0";
  for (const auto& t : prim.geometry.targets) mesh.targetNames.push_back(t.name);
  mesh.defaultWeights.assign(mesh.targetNames.size(), 0.0f);
  mesh.primitives.push_back(std::move(prim));
  asset.meshes.push_back(std::move(mesh));
  return asset;
}

Image drawWith(const GpuDevice& device, const MorphAsset& asset, const std::string& method) {
  PosedScene scene(device, asset, {.method = method});
  std::vector<std::vector<float>> w = {std::vector<float>(asset.meshes[0].targetNames.size(), 0.0f)};
  w[0][1] = 0.8f;
  w[0][4] = -0.5f;
  scene.setWeights(w);
  OffscreenRenderer renderer(device, RenderSettings{.width = 64, .height = 64});
  return renderer.render(scene.drawItems(), scene.bounds(w));
}

TEST_F(GpuTest, RunningOutOfDeviceMemoryAnywhereIsAnErrorThatLeavesNothingBehind) {
  const MorphAsset asset = smallAsset();
  for (const std::string method : {"sparse", "sparse-vertex", "dense-compute", "dense-attribute", "cpu"}) {
    SCOPED_TRACE(method);
    DeviceMemoryBudget counting(1ull << 40);
    GpuDevice device = context().device();
    device.budget = &counting;
    const Image expected = drawWith(device, asset, method);
    const std::uint64_t allocations = counting.allocationsMade();
    ASSERT_GT(allocations, 5u);
    EXPECT_EQ(counting.used(), 0u);
    for (std::uint64_t n = 0; n < allocations; ++n) {
      SCOPED_TRACE(n);
      DeviceMemoryBudget budget(1ull << 40);
      FaultInjection::failAllocation(budget, n);
      device.budget = &budget;
      try {
        drawWith(device, asset, method);
        ADD_FAILURE() << "allocation " << n << " was refused, yet the frame was drawn";
      } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("cannot allocate"));
        EXPECT_THAT(e.what(), HasSubstr("out of device memory"));
      }
      EXPECT_EQ(budget.used(), 0u) << "a refused allocation left memory behind";
      EXPECT_EQ(budget.liveAllocations(), 0u);
      // And the device is as usable as before: the same frame, bit for bit.
      const Image again = drawWith(device, asset, method);
      EXPECT_EQ(again.rgba, expected.rgba);
    }
  }
}

TEST_F(GpuTest, ASceneLargerThanItsDeviceBudgetIsRefusedNamingTheBuffer) {
  const MorphAsset asset = smallAsset();
  try {
    PosedScene scene(context().device(), asset, {.method = "sparse", .deviceBytes = 64 * 1024});
    FAIL() << "a 64 KiB budget held the scene";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fault.test"));  // the buffer's label names the mesh
    EXPECT_THAT(e.what(), HasSubstr("budget of 64.00 KiB"));
  }
  PosedScene fits(context().device(), asset, {.method = "sparse", .deviceBytes = 16 << 20});
  EXPECT_FALSE(fits.drawItems().empty());
}

// The device's allocation count is kept on every device (GpuDevice::allocations), not only under
// a profile: one past maxMemoryAllocationCount is an Error naming the limit and the buffer, before
// vkAllocateMemory (which need not report it), and each allocation is given back with its memory.
TEST_F(GpuTest, AnAllocationPastTheDevicesCountIsRefusedByName) {
  ASSERT_NE(context().device().allocations, nullptr) << "the context counts its device's allocations";
  const std::uint32_t before = context().device().allocations->live.load();
  {
    const vk::GpuBuffer held(context().device(), 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal, "held");
    EXPECT_EQ(context().device().allocations->live.load(), before + 1);
  }
  EXPECT_EQ(context().device().allocations->live.load(), before);
  DeviceAllocations counted;
  GpuDevice device = context().device();
  device.allocations = &counted;
  const auto make = [&] {
    return vk::GpuBuffer(device, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal, "the counted probe");
  };
  {
    const vk::GpuBuffer one = make(), two = make();
    EXPECT_EQ(counted.live.load(), 2u);
  }
  EXPECT_EQ(counted.live.load(), 0u);
  counted.live = context().info().properties.limits.maxMemoryAllocationCount;
  EXPECT_THAT([&] { make(); }, ::testing::ThrowsMessage<Error>(::testing::AllOf(
                                   HasSubstr("maxMemoryAllocationCount"), HasSubstr("the counted probe"))));
  counted.live = 0;
}

}  // namespace
}  // namespace sparsemorph::test
