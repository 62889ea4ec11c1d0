#pragma once
// Measuring the cost model behind `auto` (methods/cost_model.h) on a device, and its cache.
//
// What each method adds to a frame depends on the device far more than on theory, so the model
// is fitted per device from frames it draws: a few procedural meshes, every candidate method the
// device can run (MethodInfo::cost, ::needs) against the floor, interleaved rounds. Calibrating
// takes a few seconds; the model is cached per device and driver and reused by every tool.
#include <filesystem>

#include "sparsemorph/methods/cost_model.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Measures the calibration workloads on `device` (blocking, a few seconds on lavapipe).
CostModel calibrateCostModel(const GpuDevice& device);

// $SPARSEMORPH_CACHE_DIR, else $XDG_CACHE_HOME/sparsemorph, else $HOME/.cache/sparsemorph, plus
// a file name made from the device and driver.
std::filesystem::path costModelCachePath(const GpuDevice& device);
// The cached model of this device, or a fresh calibration written to the cache (a cache that
// cannot be written is not an error: the model is then measured again next time). `calibrated`
// says which it was.
CostModel loadOrCalibrateCostModel(const GpuDevice& device, bool* calibrated = nullptr);

}  // namespace sparsemorph
