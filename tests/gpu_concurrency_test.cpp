// The thread-safety contract (docs/embedding.md): instances of one evaluator are
// set and recorded from several threads at once, each into its own command buffer, with no lock
// in the library. Run in every build, and under ThreadSanitizer by scripts/tsan.sh.
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

TEST_F(GpuTest, InstancesOfOneEvaluatorAreSetAndRecordedFromManyThreads) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 4000, .targets = 10, .density = 0.2, .seed = 51});
  MorphEvaluator evaluator(context().device(), mesh);
  constexpr int kThreads = 4, kPerThread = 3;
  std::vector<MorphInstance> instances;  // made on one thread: creation uploads through the queue
  std::vector<std::vector<float>> weights;
  for (int i = 0; i < kThreads * kPerThread; ++i) {
    instances.push_back(evaluator.createInstance());
    weights.push_back(makeRandomWeights(10, 1 + i % 6, 52 + static_cast<std::uint32_t>(i), -1.0f, 2.0f));
  }
  const VkDevice device = context().device().device;
  std::vector<VkCommandPool> pools(kThreads, VK_NULL_HANDLE);
  std::vector<VkCommandBuffer> buffers(kThreads, VK_NULL_HANDLE);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
      poolInfo.queueFamilyIndex = context().device().queueFamilyIndex;
      vkCreateCommandPool(device, &poolInfo, nullptr, &pools[t]);
      VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
      alloc.commandPool = pools[t];
      alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      alloc.commandBufferCount = 1;
      vkAllocateCommandBuffers(device, &alloc, &buffers[t]);
      VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
      begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
      vkBeginCommandBuffer(buffers[t], &begin);
      for (int k = 0; k < kPerThread; ++k) {
        const int i = t * kPerThread + k;
        instances[i].setWeights(weights[i]);
        instances[i].record(buffers[t]);
      }
      vkEndCommandBuffer(buffers[t]);
    });
  }
  for (std::thread& th : threads) th.join();
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = kThreads;
  submit.pCommandBuffers = buffers.data();
  ASSERT_EQ(vkQueueSubmit(context().device().queue, 1, &submit, VK_NULL_HANDLE), VK_SUCCESS);
  ASSERT_EQ(vkQueueWaitIdle(context().device().queue), VK_SUCCESS);
  for (VkCommandPool pool : pools) vkDestroyCommandPool(device, pool, nullptr);
  for (int i = 0; i < kThreads * kPerThread; ++i) {
    SCOPED_TRACE(i);
    expectMatchesReference(mesh, instances[i], weights[i]);
  }
}

}  // namespace
}  // namespace sparsemorph::test
