#include "viewer_app.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "viewer_gpu.h"
#include "viewer_check.h"

namespace morphview {

namespace sm = sparsemorph;

namespace {

void checkUi(VkResult r) {  // ImGui's Vulkan backend reports its own calls' results here
  if (r != VK_SUCCESS) throw sm::Error(std::string("the UI's Vulkan backend: ") + sm::vkResultName(r));
}

}  // namespace

App::Gpu::Gpu(const ViewerOptions& options) {
  wireframe = options.render.wireframe;
  shading = options.render.shading;
  vsync = options.vsync;
  if (!glfwInit()) throw sm::Error("no display (is DISPLAY set? headless machines: xvfb-run morphview ...)");
  if (!glfwVulkanSupported()) throw sm::Error("GLFW finds no Vulkan loader");
  sm::ContextOptions c = options.context;
  std::uint32_t count = 0;
  const char** required = glfwGetRequiredInstanceExtensions(&count);
  for (std::uint32_t i = 0; i < count; ++i) c.instanceExtensions.emplace_back(required[i]);
  c.deviceExtensions.emplace_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  context = std::make_unique<sm::Context>(c);
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  window = glfwCreateWindow(static_cast<int>(options.render.width), static_cast<int>(options.render.height),
                            "morphview", nullptr, nullptr);
  if (!window) throw sm::Error("cannot open a window");
  VK_CHECK(glfwCreateWindowSurface(context->instance(), window, nullptr, &surface));
  swapchain = std::make_unique<Swapchain>(device(), surface, vsync);

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = device().queueFamilyIndex;
  VK_CHECK(vkCreateCommandPool(device().device, &poolInfo, nullptr, &pool));
  for (Frame& f : frames) {
    VkCommandBufferAllocateInfo a{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    a.commandPool = pool;
    a.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    a.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(device().device, &a, &f.cmd));
    const VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, nullptr, VK_FENCE_CREATE_SIGNALED_BIT};
    VK_CHECK(vkCreateFence(device().device, &fence, nullptr, &f.done));
    const VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(vkCreateSemaphore(device().device, &sem, nullptr, &f.acquired));
  }
  std::uint32_t families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device().physicalDevice, &families, nullptr);
  std::vector<VkQueueFamilyProperties> props(families);
  vkGetPhysicalDeviceQueueFamilyProperties(device().physicalDevice, &families, props.data());
  if (props.at(device().queueFamilyIndex).timestampValidBits > 0) {
    timestampPeriodNs = context->properties().limits.timestampPeriod;
    for (Frame& f : frames) {
      VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      q.queryType = VK_QUERY_TYPE_TIMESTAMP;
      q.queryCount = 2;
      VK_CHECK(vkCreateQueryPool(device().device, &q, nullptr, &f.timestamps));
    }
  }
  makeRenderer();

  initUi();
}

// Dear ImGui: its GLFW and Vulkan backends, its own descriptor pool, the font atlas uploaded.
void App::Gpu::initUi() {
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dp.maxSets = 16;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &size;
  VK_CHECK(vkCreateDescriptorPool(device().device, &dp, nullptr, &uiPool));
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working directory
  ImGui::StyleColorsDark();
  // The swapchain is sRGB (screenshots match the offscreen renderer), so the hardware encodes
  // what ImGui writes; its style colours are sRGB values, decoded here to look as designed.
  for (ImVec4& colour : ImGui::GetStyle().Colors) {
    colour = ImVec4(sm::decodeSrgb(colour.x), sm::decodeSrgb(colour.y), sm::decodeSrgb(colour.z), colour.w);
  }
  ImGui_ImplGlfw_InitForVulkan(window, true);
  ImGui_ImplVulkan_InitInfo init{};
  init.Instance = context->instance();
  init.PhysicalDevice = device().physicalDevice;
  init.Device = device().device;
  init.QueueFamily = device().queueFamilyIndex;
  init.Queue = device().queue;
  init.DescriptorPool = uiPool;
  init.MinImageCount = swapchain->minImageCount();
  init.ImageCount = std::max(swapchain->imageCount(), swapchain->minImageCount());
  init.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  init.CheckVkResultFn = checkUi;
  ImGui_ImplVulkan_Init(&init, swapchain->uiPass());
  context->submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

App::Gpu::~Gpu() {
  if (context) vkDeviceWaitIdle(device().device);
  if (ImGui::GetCurrentContext()) {
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  renderer.reset();
  if (context) {
    const VkDevice d = device().device;
    if (uiPool) vkDestroyDescriptorPool(d, uiPool, nullptr);
    for (Frame& f : frames) {
      if (f.done) vkDestroyFence(d, f.done, nullptr);
      if (f.acquired) vkDestroySemaphore(d, f.acquired, nullptr);
      if (f.timestamps) vkDestroyQueryPool(d, f.timestamps, nullptr);
    }
    if (pool) vkDestroyCommandPool(d, pool, nullptr);
    swapchain.reset();
    if (surface) vkDestroySurfaceKHR(context->instance(), surface, nullptr);
  }
  if (window) glfwDestroyWindow(window);
  glfwTerminate();
}

void App::Gpu::makeRenderer() {
  vkDeviceWaitIdle(device().device);
  sm::MeshRendererOptions o;
  o.target = {swapchain->colorFormat(), swapchain->depthFormat(), VK_SAMPLE_COUNT_1_BIT};
  o.shading = shading;
  o.wireframe = wireframe;
  o.framesInFlight = kFramesInFlight;
  renderer = std::make_unique<sm::MeshRenderer>(device(), o);
}

void App::Gpu::recreateSwapchain() {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window, &w, &h);
  swapchain->recreate(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), vsync);
  if (swapchain->valid()) ImGui_ImplVulkan_SetMinImageCount(swapchain->minImageCount());
}

App::Model::Model(const sm::GpuDevice& device, sm::MorphAsset loaded, const std::string& methodName,
                  const sm::PoseRequest& pose, std::string source)
    : asset(std::move(loaded)), state(asset), method(methodName), path(std::move(source)) {
  const auto weights = sm::resolveMeshWeights(asset, pose);
  if (pose.time && !asset.animations.empty()) {  // --time: the animation paused there
    time = *pose.time;
    animation = 0;
    for (std::size_t i = 0; i < asset.animations.size(); ++i) {
      if (asset.animations[i].name == pose.animation) animation = static_cast<int>(i);
    }
  }
  for (std::size_t m = 0; m < weights.size(); ++m) {
    for (std::size_t t = 0; t < weights[m].size(); ++t) state.meshes()[m].targets[t].value = weights[m][t];
  }
  nodeWorlds = sm::resolveNodeWorlds(asset, pose);
  sm::SceneOptions scene;
  scene.method = method;
  scene.typicalWeights = state.weights();  // what auto weighs
  for (std::uint32_t f = 0; f < kFramesInFlight; ++f) scenes.push_back(std::make_unique<sm::PosedScene>(device, asset, scene));
  method = scenes[0]->method();  // `default` named: the method it draws with
  for (const std::string& why : scenes[0]->refusedMethods()) std::fprintf(stderr, "morphview: refused: %s\n", why.c_str());
  frame();
}

void App::Model::play(const std::string& name) {
  if (asset.animations.empty()) throw sm::Error(path + ": has no animations to play");
  if (!name.empty()) {
    const auto found = std::find_if(asset.animations.begin(), asset.animations.end(),
                                    [&](const sm::WeightAnimation& a) { return a.name == name; });
    if (found == asset.animations.end()) throw sm::Error(path + ": no animation '" + name + "'");
    animation = static_cast<int>(found - asset.animations.begin());
  }
  if (animation < 0) animation = 0;
  playing = true;
}

void App::Model::animate(float dt, bool scrubbed) {
  if (animation < 0 || asset.animations.empty() || (!playing && !scrubbed)) return;
  const sm::WeightAnimation& a = asset.animations.at(static_cast<std::size_t>(animation));
  if (playing) {
    time += dt * speed;
    const float length = a.end - a.start;
    if (time > a.end || time < a.start) {
      if (loop && length > 0.0f) {
        time = a.start + std::fmod(std::fmod(time - a.start, length) + length, length);
      } else {
        time = std::clamp(time, a.start, a.end);
        playing = false;
      }
    }
  }
  sm::PoseRequest request;
  request.time = time;
  request.animation = a.name;
  state.follow(sm::resolveMeshWeights(asset, request));
  nodeWorlds = sm::resolveNodeWorlds(asset, request);  // node channels move nodes and skeletons
}

void App::Model::setHeat(const sm::GpuDevice& device, bool on) {
  heat = on;
  if (!on || !heatScenes.empty()) return;
  for (std::uint32_t f = 0; f < kFramesInFlight; ++f) heatScenes.push_back(std::make_unique<sm::PosedScene>(device, asset));
}

std::vector<std::vector<float>> App::Model::drawnWeights() const {
  auto weights = state.weights();
  if (!heat || hoveredMesh < 0) return weights;
  for (auto& mesh : weights) std::fill(mesh.begin(), mesh.end(), 0.0f);
  weights.at(static_cast<std::size_t>(hoveredMesh)).at(static_cast<std::size_t>(hoveredTarget)) = 1.0f;
  return weights;
}

// As morphrender frames: the asset at rest, over the whole of the animation chosen.
sm::Bounds App::Model::restFraming() const {
  sm::PoseRequest rest;
  if (animation >= 0) {
    rest.time = time;
    rest.animation = std::to_string(animation);
  }
  return sm::framingBounds(asset, rest);
}

void App::Model::frame() {
  framing = restFraming();
  zoom = 1.0f;
  pan = glm::vec3(0.0f);
}

sm::Bounds App::Model::view() const {
  if (framing.empty()) return framing;
  const glm::vec3 centre = 0.5f * (framing.min + framing.max) + pan;
  const glm::vec3 half = 0.5f * (framing.max - framing.min) * zoom;
  sm::Bounds b;
  b.add(centre - half);
  b.add(centre + half);
  return b;
}

// The asset is read before any window opens: a bad file fails without a display.
App::App(const ViewerOptions& options) : options_(options) {
  sm::MorphAsset first = sm::loadAsset(options.asset, options.targets);
  gpu_ = std::make_unique<Gpu>(options);
  glfwSetWindowUserPointer(gpu_->window, this);
  glfwSetDropCallback(gpu_->window, [](GLFWwindow* w, int count, const char** paths) {
    if (count > 0) static_cast<App*>(glfwGetWindowUserPointer(w))->dropped_ = paths[0];
  });
  glfwSetScrollCallback(gpu_->window, [](GLFWwindow* w, double x, double y) {
    ImGui_ImplGlfw_ScrollCallback(w, x, y);
    App* app = static_cast<App*>(glfwGetWindowUserPointer(w));
    if (app->model_ && !ImGui::GetIO().WantCaptureMouse) {
      app->model_->zoom = std::clamp(app->model_->zoom * (y > 0 ? 0.9f : 1.0f / 0.9f), 0.05f, 20.0f);
    }
  });
  install(std::move(first), options.asset.string());
}

App::~App() = default;

void App::load(const std::filesystem::path& asset, const std::vector<std::filesystem::path>& targets) {
  install(sm::loadAsset(asset, targets), asset.string());
}

void App::install(sm::MorphAsset loaded, const std::string& source) {
  vkDeviceWaitIdle(gpu_->device().device);
  const std::string method = model_ ? model_->method : options_.method;
  model_.reset();  // the old scenes' GPU memory first
  model_ = std::make_unique<Model>(gpu_->device(), std::move(loaded), method, options_.pose, source);
  model_->setHeat(gpu_->device(), gpu_->shading == sm::Shading::Heat);
}

void App::setMethod(const std::string& method) {
  if (method == model_->method) return;
  vkDeviceWaitIdle(gpu_->device().device);
  sm::SceneOptions scene;
  scene.method = method;
  scene.typicalWeights = model_->state.weights();  // auto: the cheapest for the pose on screen
  std::vector<std::unique_ptr<sm::PosedScene>> scenes;
  for (std::uint32_t f = 0; f < kFramesInFlight; ++f) {
    scenes.push_back(std::make_unique<sm::PosedScene>(gpu_->device(), model_->asset, scene));
  }
  model_->method = scenes[0]->method();  // `default`: the method it drew with; the heat map keeps its own sparse scenes
  model_->scenes = std::move(scenes);
}

std::uint64_t App::activeDeltas() const {
  const auto weights = model_->state.weights();
  std::uint64_t n = 0;
  for (std::size_t m = 0; m < model_->asset.meshes.size(); ++m) {
    for (const sm::AssetPrimitive& prim : model_->asset.meshes[m].primitives) {
      for (std::size_t t = 0; t < prim.geometry.targets.size() && t < weights[m].size(); ++t) {
        if (weights[m][t] != 0.0f) n += prim.geometry.targets[t].deltas.size();
      }
    }
  }
  return n;
}

}  // namespace morphview
