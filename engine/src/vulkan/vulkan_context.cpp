#include "sparsemorph/vulkan/context.h"

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>

#include "util/cache_dir.h"
#include "vulkan/gpu_buffer.h"
#include "sparsemorph/error.h"
#include "vulkan/vk_check.h"

namespace sparsemorph {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

const char* deviceTypeName(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other";
  }
}

bool envFlag(const char* name) {
  const char* value = std::getenv(name);
  return value && *value && std::strcmp(value, "0") != 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool layerAvailable(const char* name) {
  std::uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (const auto& layer : layers) {
    if (std::strcmp(layer.layerName, name) == 0) return true;
  }
  return false;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  std::uint32_t count = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  devices.resize(count);
  return devices;
}

}  // namespace

struct Context::Impl {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  GpuDevice device{};
  DeviceAllocations allocations;  // GpuDevice::allocations: every allocation on the device, counted
  DeviceInfo info;  // the device as presented (GpuDevice::info points here under a profile)
  VkPhysicalDeviceProperties& properties = info.properties;
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  bool validation = false;
  bool printMessages = true;
  std::filesystem::path pipelineCachePath;  // empty: no cache kept between runs
  std::string pipelineCacheStatus;

  std::atomic<std::uint32_t> errors{0};
  std::atomic<std::uint32_t> warnings{0};
  mutable std::mutex messagesMutex;
  std::vector<std::string> messages;

  ~Impl() {
    if (device.device) {
      vkDeviceWaitIdle(device.device);
      savePipelineCache();
      vkDestroyDevice(device.device, nullptr);
    }
    if (messenger) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
  }

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT types,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Impl*>(user);
    const char* kind = "info";
    // Only the layer's validation and performance findings count. The loader reports its own
    // general messages through the same messenger (for example which layers VK_INSTANCE_LAYERS or
    // VK_LOADER_LAYERS_ENABLE added, at warning severity); they say nothing about our usage.
    const bool counted = (types & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT)) != 0;
    if (!counted) {
      kind = "loader";
    } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
      self->errors.fetch_add(1);
      kind = "error";
    } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
      self->warnings.fetch_add(1);
      kind = "warning";
    }
    std::string text = std::string("[vulkan ") + kind + "] " + (data->pMessage ? data->pMessage : "");
    if (self->printMessages) std::fprintf(stderr, "%s\n", text.c_str());
    if (!counted) return VK_FALSE;
    std::lock_guard lock(self->messagesMutex);
    self->messages.push_back(std::move(text));
    return VK_FALSE;
  }

  void createInstance(const ContextOptions& options) {
    validation = options.validation == Validation::On ||
                 (options.validation == Validation::FromEnvironment && envFlag("SPARSEMORPH_VALIDATION"));
    printMessages = options.printMessages;
    if (validation && !layerAvailable(kValidationLayer)) {
      throw Error(std::string("validation was requested but ") + kValidationLayer +
                  " is not installed (Debian package vulkan-validationlayers)");
    }
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "sparsemorph";
    app.pEngineName = "sparsemorph";
    app.apiVersion = VK_API_VERSION_1_3;

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = &Impl::onMessage;
    messengerInfo.pUserData = this;
    // ContextOptions::gpuAssistedValidation: GPU-assisted validation in place of synchronization
    // validation (the layer runs the two apart).
    const bool gpuAssisted = options.gpuAssistedValidation || envFlag("SPARSEMORPH_GPU_VALIDATION");
    const VkValidationFeatureEnableEXT enables[] = {gpuAssisted ? VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT
                                                                : VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    if (validation) {
      layers.push_back(kValidationLayer);
      extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
      // The messenger in pNext also reports what happens inside vkCreate/DestroyInstance.
      if (options.synchronizationValidation || gpuAssisted) {
        features.pNext = &messengerInfo;
        info.pNext = &features;
      } else {
        info.pNext = &messengerInfo;
      }
    }
    for (const std::string& e : options.instanceExtensions) extensions.push_back(e.c_str());
    info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    const VkResult created = vkCreateInstance(&info, nullptr, &instance);
    if (created == VK_ERROR_EXTENSION_NOT_PRESENT) {
      std::string list;
      for (const char* e : extensions) list += std::string(list.empty() ? "" : ", ") + e;
      throw Error("the Vulkan instance lacks one of the extensions " + list);
    }
    VK_CHECK(created);
    if (validation) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
      if (!create) throw Error("the validation layer offers no vkCreateDebugUtilsMessengerEXT");
      VK_CHECK(create(instance, &messengerInfo, nullptr, &messenger));
    }
  }

  VkPhysicalDevice chooseDevice(const ContextOptions& options) {
    const std::vector<VkPhysicalDevice> devices = physicalDevices(instance);
    if (devices.empty()) {
      throw Error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    }
    std::string name = options.deviceName;
    int index = options.deviceIndex;
    if (name.empty() && index < 0) {
      if (const char* env = std::getenv("SPARSEMORPH_DEVICE"); env && *env) {
        char* end = nullptr;
        const long parsed = std::strtol(env, &end, 10);
        if (end && *end == '\0') {
          index = static_cast<int>(parsed);
        } else {
          name = env;
        }
      }
    }
    std::string available;
    for (std::size_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      available += "\n  " + std::to_string(i) + ": " + p.deviceName;
    }
    if (index >= 0) {
      if (static_cast<std::size_t>(index) >= devices.size()) {
        throw RequestError("device index " + std::to_string(index) + " is out of range; devices:" + available);
      }
      return devices[static_cast<std::size_t>(index)];
    }
    if (!name.empty()) {
      for (VkPhysicalDevice d : devices) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        if (lower(p.deviceName).find(lower(name)) != std::string::npos) return d;
      }
      throw RequestError("no Vulkan device's name contains '" + name + "'; devices:" + available);
    }
    // The fastest kind present; of one kind, the most device-local memory.
    const auto rank = [](VkPhysicalDevice d) {
      const DeviceInfo info = queryPhysicalDevice(d);
      int kind = 0;
      switch (info.properties.deviceType) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: kind = 4; break;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: kind = 3; break;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: kind = 2; break;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: kind = 1; break;
        default: break;
      }
      VkDeviceSize local = 0;
      for (std::uint32_t h = 0; h < info.memory.memoryHeapCount; ++h) {
        if (info.memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) local += info.memory.memoryHeaps[h].size;
      }
      return std::pair<int, VkDeviceSize>(kind, local);
    };
    return *std::max_element(devices.begin(), devices.end(),
                             [&](VkPhysicalDevice a, VkPhysicalDevice b) { return rank(a) < rank(b); });
  }

  // The pipeline cache, from the cache directory where a file for this device and driver is
  // (keyed by pipelineCacheUUID). A file whose header is not this device's, or is cut short, is
  // ignored with a warning: the driver would reject it anyway, and saying so explains a slow start.
  void createPipelineCache() {
    VkPhysicalDeviceProperties real;
    vkGetPhysicalDeviceProperties(device.physicalDevice, &real);
    std::string uuid;
    for (const std::uint8_t b : real.pipelineCacheUUID) {
      static const char* hex = "0123456789abcdef";
      uuid += hex[b >> 4];
      uuid += hex[b & 15];
    }
    pipelineCachePath = util::cacheDirectory() / util::cacheFileName("pipeline-cache-" + std::string(real.deviceName) +
                                                                     "-" + uuid + ".bin");
    std::string data;
    if (std::ifstream in(pipelineCachePath, std::ios::binary); in) {
      data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      VkPipelineCacheHeaderVersionOne header{};
      const bool whole = data.size() >= sizeof header;
      if (whole) std::memcpy(&header, data.data(), sizeof header);
      const bool ours = whole && header.headerSize >= sizeof header &&
                        header.headerVersion == VK_PIPELINE_CACHE_HEADER_VERSION_ONE && header.vendorID == real.vendorID &&
                        header.deviceID == real.deviceID &&
                        std::memcmp(header.pipelineCacheUUID, real.pipelineCacheUUID, VK_UUID_SIZE) == 0;
      if (!ours) {
        pipelineCacheStatus = "ignored " + pipelineCachePath.string() + ": not a pipeline cache of this device and driver";
        std::fprintf(stderr, "sparsemorph: warning: %s\n", pipelineCacheStatus.c_str());
        data.clear();
      } else {
        pipelineCacheStatus = "loaded " + std::to_string(data.size()) + " bytes from " + pipelineCachePath.string();
      }
    } else {
      pipelineCacheStatus = "none yet at " + pipelineCachePath.string();
    }
    VkPipelineCacheCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    info.initialDataSize = data.size();
    info.pInitialData = data.empty() ? nullptr : data.data();
    VK_CHECK(vkCreatePipelineCache(device.device, &info, nullptr, &device.pipelineCache));
  }

  void savePipelineCache() {
    if (!device.pipelineCache) return;
    std::size_t size = 0;
    if (vkGetPipelineCacheData(device.device, device.pipelineCache, &size, nullptr) == VK_SUCCESS && size > 0) {
      std::string data(size, '\0');
      if (vkGetPipelineCacheData(device.device, device.pipelineCache, &size, data.data()) == VK_SUCCESS) {
        data.resize(size);
        (void)util::writeFileAtomically(pipelineCachePath, data);  // a read-only cache directory: no cache
      }
    }
    vkDestroyPipelineCache(device.device, device.pipelineCache, nullptr);
    device.pipelineCache = VK_NULL_HANDLE;
  }

  // The extensions the caller asked for (an Error naming a missing one), and VK_EXT_memory_budget
  // where offered (heap room for memory placement). The strings live in `options` and static data.
  std::vector<const char*> deviceExtensions(VkPhysicalDevice physical, const ContextOptions& options) const {
    std::uint32_t available = 0;
    vkEnumerateDeviceExtensionProperties(physical, nullptr, &available, nullptr);
    std::vector<VkExtensionProperties> offered(available);
    vkEnumerateDeviceExtensionProperties(physical, nullptr, &available, offered.data());
    std::vector<const char*> extensions;
    if (info.memoryBudgetExtension) extensions.push_back(VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);  // heap room
    for (const std::string& e : options.deviceExtensions) {
      if (e == VK_EXT_MEMORY_BUDGET_EXTENSION_NAME && info.memoryBudgetExtension) continue;
      const bool has = std::any_of(offered.begin(), offered.end(),
                                   [&](const VkExtensionProperties& p) { return e == p.extensionName; });
      if (!has) throw Error(std::string("device '") + properties.deviceName + "' lacks the extension " + e);
      extensions.push_back(e.c_str());
    }
    return extensions;
  }

  void createDevice(VkPhysicalDevice physical, const ContextOptions& options) {
    info = queryPhysicalDevice(physical);
    std::string profile = options.profile;
    if (const char* env = std::getenv("SPARSEMORPH_DEVICE_PROFILE"); profile.empty() && env && *env) profile = env;
    if (!profile.empty()) info = applyDeviceProfile(info, profile);
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(physical, &props2);
    if (properties.apiVersion < VK_API_VERSION_1_2) {
      throw Error(std::string("device '") + properties.deviceName + "' offers Vulkan " +
                  std::to_string(VK_API_VERSION_MAJOR(properties.apiVersion)) + "." +
                  std::to_string(VK_API_VERSION_MINOR(properties.apiVersion)) + "; sparsemorph needs 1.2");
    }
    // Everything the library can use that the device offers, or exactly what the caller asked for
    // (a test standing in for a device without some feature). A method that needs more refuses
    // by name when it is made (MethodInfo::needs).
    const DeviceFeatures supported = info.supported;  // under a profile, what it has
    DeviceFeatures enable = options.features.value_or(DeviceFeatures{});
    if (!options.features) {
      enable = libraryFeatures();
      enable.fillModeNonSolid = true;
      for (bool DeviceFeatures::*f : {&DeviceFeatures::shaderInt64, &DeviceFeatures::storageBufferArrayDynamicIndexing,
                                      &DeviceFeatures::shaderBufferInt64Atomics, &DeviceFeatures::dynamicRendering,
                                      &DeviceFeatures::fillModeNonSolid, &DeviceFeatures::subgroupSizeControl,
                                      &DeviceFeatures::computeFullSubgroups}) {
        enable.*f = enable.*f && supported.*f;
      }
    } else {
      GpuDevice probe;
      probe.physicalDevice = physical;
      probe.info = &info;
      requireFeatures(probe, enable, "the context");
    }
    enable.subgroupArithmetic = supported.subgroupArithmetic;
    const std::vector<VkQueueFamilyProperties>& families = info.queueFamilies;
    const auto familyCount = static_cast<std::uint32_t>(families.size());
    std::uint32_t family = UINT32_MAX;
    for (std::uint32_t i = 0; i < familyCount && family == UINT32_MAX; ++i) {
      const VkQueueFlags want = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if ((families[i].queueFlags & want) == want) family = i;
    }
    if (family == UINT32_MAX) {
      throw Error(std::string("device '") + properties.deviceName + "' has no graphics+compute queue");
    }
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = family;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;

    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    v13.dynamicRendering = enable.dynamicRendering;
    v13.subgroupSizeControl = enable.subgroupSizeControl;
    v13.computeFullSubgroups = enable.computeFullSubgroups;
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    if (properties.apiVersion >= VK_API_VERSION_1_3) v12.pNext = &v13;
    v12.shaderBufferInt64Atomics = enable.shaderBufferInt64Atomics;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    features.features.shaderInt64 = enable.shaderInt64;
    features.features.shaderStorageBufferArrayDynamicIndexing = enable.storageBufferArrayDynamicIndexing;
    features.features.fillModeNonSolid = enable.fillModeNonSolid;
    VkDeviceCreateInfo createInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    createInfo.queueCreateInfoCount = 1;
    createInfo.pQueueCreateInfos = &queueInfo;
    const std::vector<const char*> extensions = deviceExtensions(physical, options);
    createInfo.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    createInfo.ppEnabledExtensionNames = extensions.data();
    VK_CHECK(vkCreateDevice(physical, &createInfo, nullptr, &device.device));
    device.physicalDevice = physical;
    device.allocations = &allocations;
    device.enabled = enabledFeatures(physical, createInfo);
    if (!info.profile.empty()) {
      device.info = &info;
      const std::string presented = std::string(info.properties.deviceName) + " as " + info.profile;
      std::snprintf(info.properties.deviceName, sizeof info.properties.deviceName, "%s", presented.c_str());
    }
    device.queueFamilyIndex = family;
    vkGetDeviceQueue(device.device, family, 0, &device.queue);
  }
};

Context::Context(const ContextOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->createInstance(options);
  impl_->createDevice(impl_->chooseDevice(options), options);
  impl_->createPipelineCache();
}

Context::~Context() = default;

const GpuDevice& Context::device() const { return impl_->device; }
VkInstance Context::instance() const { return impl_->instance; }
const VkPhysicalDeviceProperties& Context::properties() const { return impl_->properties; }
const DeviceInfo& Context::info() const { return impl_->info; }
std::string Context::pipelineCacheStatus() const { return impl_->pipelineCacheStatus; }
std::string Context::deviceName() const { return impl_->properties.deviceName; }
std::string Context::driverDescription() const {
  return std::string(impl_->driver.driverName) + " " + impl_->driver.driverInfo;
}
bool Context::validationEnabled() const { return impl_->validation; }
std::uint32_t Context::validationErrors() const { return impl_->errors.load(); }
std::uint32_t Context::validationWarnings() const { return impl_->warnings.load(); }
std::vector<std::string> Context::validationMessages() const {
  std::lock_guard lock(impl_->messagesMutex);
  return impl_->messages;
}
void Context::clearValidationMessages() {
  std::lock_guard lock(impl_->messagesMutex);
  impl_->messages.clear();
  impl_->errors = 0;
  impl_->warnings = 0;
}

void Context::submitAndWait(const std::function<void(VkCommandBuffer)>& record) {
  vk::submitOneShot(impl_->device, record);
}

std::vector<std::string> Context::listDevices() {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  VkInstance instance = VK_NULL_HANDLE;
  VK_CHECK(vkCreateInstance(&info, nullptr, &instance));
  std::vector<std::string> out;
  try {
    const auto devices = physicalDevices(instance);
    for (std::size_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      out.push_back(std::to_string(i) + ": " + p.deviceName + " (" + deviceTypeName(p.deviceType) + ")");
    }
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

}  // namespace sparsemorph
