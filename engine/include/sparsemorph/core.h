#pragma once
// The library's core part (CMake target sparsemorph::core): Vulkan, GLM and threads, no file
// formats. What an engine needs to morph and draw with its own device and command buffers comes
// first: the device it brings (GpuDevice), the data model (MorphMesh), the mesh on the device
// (GpuMesh), the sparse evaluator and its batches, the morph-method interface and the recording
// renderer. Then the rest of the core: the headless Context, the CPU reference, delta pruning,
// procedural meshes, the dense and cpu methods' data, cameras, the offscreen renderer and the
// cost model behind `auto`. The scene is in scene.h, loaders in assets.h, tools in tools.h.
#include "sparsemorph/error.h"
#include "sparsemorph/statistics.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/methods/sparse/morph_batch.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "sparsemorph/vulkan/gpu_device.h"
#include "sparsemorph/vulkan/memory_budget.h"

#include "sparsemorph/methods/cost_model.h"
#include "sparsemorph/methods/cpu/cpu_morph.h"
#include "sparsemorph/methods/dense_compute/dense_morph.h"
#include "sparsemorph/morph/delta_pruning.h"
#include "sparsemorph/morph/procedural_mesh.h"
#include "sparsemorph/morph/reference_evaluator.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/cost_calibration.h"
#include "sparsemorph/render/image.h"
#include "sparsemorph/render/interleaved_rounds.h"
#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/vulkan/context.h"
#include "sparsemorph/vulkan/device_info.h"
#include "sparsemorph/vulkan/device_objects.h"
