#pragma once
// A headless Context that makes a device the library can use (the fastest present by default), with the
// Khronos validation layer on request, for tools and tests. Engines bring their own GpuDevice.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/vulkan/device_info.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

enum class Validation {
  FromEnvironment,  // on when SPARSEMORPH_VALIDATION=1
  Off,
  On,
};

struct ContextOptions {
  // Device choice: a substring of the device name (case ignored), or an index in
  // vkEnumeratePhysicalDevices order. Empty / -1: SPARSEMORPH_DEVICE (name or index) if set, else
  // the fastest kind present: a discrete GPU, then integrated, virtual, CPU (lavapipe); devices of
  // one kind by the size of their device-local memory. The tests pin lavapipe (SPARSEMORPH_DEVICE).
  std::string deviceName;
  int deviceIndex = -1;
  // A device profile (device_info.h) the device is presented as: "vulkan-minimum",
  // "nvidia-like", ... Empty: SPARSEMORPH_DEVICE_PROFILE if set, else the device as it is. An
  // unknown name is a RequestError listing them.
  std::string profile;
  Validation validation = Validation::FromEnvironment;
  bool synchronizationValidation = true;  // applies when validation is on
  // GPU-assisted validation (shader reads and writes of storage and texel buffers out of bounds)
  // in place of synchronization validation, which the layer runs apart; also
  // SPARSEMORPH_GPU_VALIDATION=1. Applies when validation is on.
  bool gpuAssistedValidation = false;
  bool printMessages = true;              // echo validation messages to stderr
  // Extra extensions, e.g. a window system's (glfwGetRequiredInstanceExtensions, VK_KHR_swapchain)
  // for an interactive viewer. A missing one is an Error naming it and the device.
  std::vector<std::string> instanceExtensions;
  std::vector<std::string> deviceExtensions;
  // The features to enable (GpuDevice::enabled reports them). Unset: everything the library can
  // use that the device supports. Set: exactly these, an Error when the device lacks one; a test
  // stands in for a device without a feature this way.
  std::optional<DeviceFeatures> features;
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const GpuDevice& device() const;
  VkInstance instance() const;
  const VkPhysicalDeviceProperties& properties() const;  // as the profile presents it, if any
  const DeviceInfo& info() const;                         // everything the library reads of the device
  // Its VkPipelineCache (GpuDevice::pipelineCache), read from the cache directory when made and
  // written back when the Context goes: "loaded N bytes from ...", "none yet at ...", or
  // "ignored ...: not a pipeline cache of this device and driver" (also warned on stderr).
  std::string pipelineCacheStatus() const;
  std::string deviceName() const;
  std::string driverDescription() const;  // driver name and info, e.g. "llvmpipe Mesa 22.3.6 ..."

  bool validationEnabled() const;
  // Counts of validation-layer messages of severity error / warning since the last clear.
  std::uint32_t validationErrors() const;
  std::uint32_t validationWarnings() const;
  std::vector<std::string> validationMessages() const;
  void clearValidationMessages();

  // Records into a fresh primary command buffer, submits it on the context's queue and waits.
  void submitAndWait(const std::function<void(VkCommandBuffer)>& record);

  // "index: name (type)" for every physical device, for --list-devices style output.
  static std::vector<std::string> listDevices();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
