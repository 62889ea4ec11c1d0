#pragma once
// The engine-facing core, all an engine needs to morph and draw with its own device and command
// buffers: the device it brings (GpuDevice), the data model (MorphMesh), the sparse evaluator,
// the morph-method interface and the recording renderer. Loaders, the scene, offscreen rendering
// and tools are in sparsemorph.h.
#include "sparsemorph/error.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/morph_batch.h"
#include "sparsemorph/morph/morph_evaluator.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "sparsemorph/vulkan/gpu_device.h"
#include "sparsemorph/vulkan/host_allocator.h"
#include "sparsemorph/vulkan/memory_budget.h"
