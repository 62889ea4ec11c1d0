// An engine's way in: its own VkInstance and VkDevice (with the features the library needs
// enabled and told to it), its own colour target (sRGB: the shaders write linear colour) and
// command buffer, and the library's recording renderer drawing a glTF asset posed by target
// names, with the file's materials and textures. Writes the image as a PNG.
//   embed ASSET.glb OUT.png [TARGET=WEIGHT ...]       e.g. embed head.glb head.png jawOpen=1
#include <cstddef>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <sparsemorph/assets.h>

using namespace sparsemorph;

namespace {

constexpr std::uint32_t kSize = 512;

// What the engine owns. The library never creates or destroys any of it.
struct EngineDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t family = 0;
  DeviceFeatures enabled;
  ~EngineDevice() {
    if (device) vkDestroyDevice(device, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

// A queue family with graphics and compute, or -1.
int graphicsAndCompute(VkPhysicalDevice physical) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (std::uint32_t f = 0; f < count; ++f) {
    if ((families[f].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) == (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) {
      return static_cast<int>(f);
    }
  }
  return -1;
}

// Vulkan 1.3; the first device with everything the library uses (missingDeviceFeatures).
void createDevice(EngineDevice& e) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "sparsemorph embed example";
  app.apiVersion = VK_API_VERSION_1_3;
  VkInstanceCreateInfo instanceInfo{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  instanceInfo.pApplicationInfo = &app;
  checkVk(vkCreateInstance(&instanceInfo, nullptr, &e.instance), "vkCreateInstance");
  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(e.instance, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(e.instance, &count, devices.data());
  for (VkPhysicalDevice d : devices) {
    if (missingDeviceFeatures(d).empty() && graphicsAndCompute(d) >= 0) {
      e.physical = d;
      e.family = static_cast<std::uint32_t>(graphicsAndCompute(d));
      break;
    }
  }
  if (!e.physical) throw Error("no Vulkan device has what sparsemorph needs");
  VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  v13.dynamicRendering = VK_TRUE;  // the renderer draws inside vkCmdBeginRendering
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v13};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  // What the library uses and this device has: 64-bit atomics where present, ...
  enableRequiredFeatures(e.physical, features.features, v12, &v13);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = e.family;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  checkVk(vkCreateDevice(e.physical, &deviceInfo, nullptr, &e.device), "vkCreateDevice");
  e.enabled = enabledFeatures(e.physical, deviceInfo);  // what the library checks each method against
  vkGetDeviceQueue(e.device, e.family, 0, &e.queue);
}

// One frame: the morph passes, then the engine's rendering with the renderer's draws in it, then
// a copy of the colour target for the PNG.
void recordFrame(VkCommandBuffer cmd, MeshRenderer& renderer, std::span<const DrawItem> items, const DrawView& view,
                 const DeviceImage& color, const DeviceImage& depth, const HostBuffer& pixels) {
  MeshRenderer::recordMorphs(cmd, items);  // outside the rendering, before it
  const auto attachment = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                          VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  imageBarrier(cmd, color.image(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
               VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, attachment, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  imageBarrier(cmd, depth.image(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
               VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, attachment,
               VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
  VkRenderingAttachmentInfo colorInfo{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  colorInfo.imageView = color.view();
  colorInfo.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  colorInfo.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  colorInfo.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  colorInfo.clearValue.color = {{0.05f, 0.06f, 0.08f, 1.0f}};  // linear, as the shaders write
  VkRenderingAttachmentInfo depthInfo{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depthInfo.imageView = depth.view();
  depthInfo.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depthInfo.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depthInfo.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depthInfo.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
  rendering.renderArea = {{0, 0}, {kSize, kSize}};
  rendering.layerCount = 1;
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachments = &colorInfo;
  rendering.pDepthAttachment = &depthInfo;
  vkCmdBeginRendering(cmd, &rendering);
  renderer.record(cmd, items, view);  // no submit, no wait
  vkCmdEndRendering(cmd);
  imageBarrier(cmd, color.image(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
               VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {kSize, kSize, 1};
  vkCmdCopyImageToBuffer(cmd, color.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, pixels.buffer(), 1, &region);
  const VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0, nullptr);
}

// Records with `record`, submits on the engine's queue and waits.
template <typename Record>
void submitAndWait(const EngineDevice& e, Record&& record) {
  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.queueFamilyIndex = e.family;
  VkCommandPool pool = VK_NULL_HANDLE;
  checkVk(vkCreateCommandPool(e.device, &poolInfo, nullptr, &pool), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo allocInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  allocInfo.commandPool = pool;
  allocInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocInfo.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  checkVk(vkAllocateCommandBuffers(e.device, &allocInfo, &cmd), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  checkVk(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
  record(cmd);
  checkVk(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  checkVk(vkQueueSubmit(e.queue, 1, &submit, VK_NULL_HANDLE), "vkQueueSubmit");
  checkVk(vkQueueWaitIdle(e.queue), "vkQueueWaitIdle");
  vkDestroyCommandPool(e.device, pool, nullptr);
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::fprintf(stderr, "usage: embed ASSET.glb OUT.png [TARGET=WEIGHT ...]\n");
    return 2;
  }
  EngineDevice engine;
  createDevice(engine);
  GpuDevice gpu{engine.physical, engine.device, engine.queue, engine.family};
  gpu.enabled = engine.enabled;
  {  // the library's objects go before the engine's device
    const MorphAsset asset = loadAsset(argv[1]);
    PoseRequest pose;  // weights by target name, as an animation system would set them
    for (int i = 3; i < argc; ++i) {
      const std::string a = argv[i];
      const auto eq = a.rfind('=');
      if (eq == std::string::npos) throw Error("'" + a + "' is not TARGET=WEIGHT");
      pose.namedWeights.emplace_back(a.substr(0, eq), std::stof(a.substr(eq + 1)));
    }
    const std::vector<std::vector<float>> weights = resolveMeshWeights(asset, pose);  // one array per mesh

    // Per primitive: the mesh on the device, a morph, and a draw with the file's material.
    std::vector<std::unique_ptr<GpuMesh>> meshes;
    std::vector<std::unique_ptr<MeshMorph>> morphs;
    std::vector<DrawItem> items;
    Bounds bounds;
    for (const AssetNode& node : drawnNodes(asset)) {
      for (const AssetPrimitive& prim : asset.meshes[node.mesh].primitives) {
        meshes.push_back(std::make_unique<GpuMesh>(gpu, prim.geometry));
        morphs.push_back(createMorph("sparse-vertex", {prim.geometry, *meshes.back()}));
        morphs.back()->setWeights(weights[node.mesh]);
        const TextureImage* texture = prim.baseColorTexture >= 0 ? &asset.textures.at(prim.baseColorTexture) : nullptr;
        items.push_back({morphs.back().get(), node.world, prim.baseColor, texture, prim.doubleSided});
        bounds.add(conservativeBounds(prim.geometry, weights[node.mesh]).transformed(node.world));
      }
    }

    const RenderTargetFormat target{VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_D32_SFLOAT, VK_SAMPLE_COUNT_1_BIT};
    MeshRenderer renderer(gpu, {.target = target});
    renderer.prepare(items);  // pipelines and textures now, not in the frame
    const DeviceImage color(gpu, target.color, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            target.samples, kSize, kSize, VK_IMAGE_ASPECT_COLOR_BIT, "example colour target");
    const DeviceImage depth(gpu, target.depth, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, target.samples, kSize, kSize,
                            VK_IMAGE_ASPECT_DEPTH_BIT, "example depth target");
    const HostBuffer pixels(gpu, VkDeviceSize(kSize) * kSize * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, "example read-back");
    const DrawView view{frameCamera(Camera{}, bounds, 1.0f), {0.0f, 0.0f, float(kSize), float(kSize), 0.0f, 1.0f},
                        {{0, 0}, {kSize, kSize}}};
    submitAndWait(engine, [&](VkCommandBuffer cmd) { recordFrame(cmd, renderer, items, view, color, depth, pixels); });

    const std::vector<std::byte> bytes = pixels.read();  // sRGB-encoded 8-bit RGBA
    Image image{kSize, kSize, std::vector<float>(bytes.size())};
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      const float encoded = static_cast<float>(std::to_integer<unsigned>(bytes[i])) / 255.0f;
      image.rgba[i] = i % 4 == 3 ? encoded : decodeSrgb(encoded);  // saveImage takes linear colour
    }
    saveImage(image, argv[2]);
    std::printf("%s: %ux%u, %zu primitives drawn by sparse-vertex on the engine's device\n", argv[2], kSize, kSize,
                items.size());
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "embed: %s\n", e.what());
  return 1;
}
