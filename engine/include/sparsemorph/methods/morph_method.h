#pragma once
// The morph-method interface: one small class per way of evaluating a morph, behind one pointer.
//
// Layer `methods/` owns the per-method GPU and host data (dense records, CPU deltas, sparse
// instances) and says what the vertex shader binds. It uses `morph/` and `vulkan/`, never the
// renderer or the assets. The renderer, the scene and morphbench hold a `MeshMorph*` and never
// ask which method it is.
//
// The methods, by the names every tool shares (morphMethods() lists them in this order):
//   none             the base mesh drawn unmorphed (the benchmark's floor)
//   sparse           the GPU-driven sparse evaluator (morph/morph_evaluator.h)
//   sparse-vertex    the sparse deltas fetched in the vertex stage, active targets only, no
//                    compute pass (sparse_vertex_method.cpp, shaders/sparse_vertex_interface.h)
//   dense-compute    dense per-target deltas, a compute pass per vertex (dense_morph.h)
//   dense-attribute  dense deltas as vertex attributes summed in the vertex shader (dense_morph.h)
//   cpu              multi-threaded sparse accumulate on the CPU plus upload (cpu_morph.h)
//   auto             not a method: the cheapest of the candidates for the mesh's load on this
//                    device, by its measured cost model (cost_model.h); every entry point takes it
// Adding a method: one file under engine/src/methods/ defining `MethodInfo <name>Method()` (its
// factory, what it needs from the device, its cost traits), one line in the list of
// engine/src/methods/method_registry.cpp, and its file in engine/CMakeLists.txt.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <vulkan/vulkan.h>

#include "sparsemorph/methods/method_traits.h"
#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/morph/morph_evaluator.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

struct CostModel;  // cost_model.h

// Per-method choices; each method reads the ones that concern it.
struct MethodOptions {
  // sparse: the vertex shader adds the accumulator to the base (no pass over all vertices).
  // Otherwise the finalize pass runs and the finalized buffer is drawn.
  bool fused = true;
  AttributeBinding binding = AttributeBinding::AllTargets;  // dense-attribute
  AttributeLayout attributeLayout = AttributeLayout::Classic;  // dense-attribute
  unsigned cpuThreads = 0;                                  // cpu: 0 picks every core
  // sparse: the evaluator's threshold and limits (its skin is the GpuMesh's). Morphs of one
  // GpuMesh with the same options share one evaluator.
  EvaluatorOptions evaluator = {};
  // auto: the device's cost model (loadOrCalibrateCostModel() in render/cost_calibration.h);
  // createMorphs("auto", ...) without one is an Error.
  const CostModel* costModel = nullptr;
};

// What a method is built from: the mesh's data and its GpuMesh (base vertices, tangents,
// indices, uvs, skin), which every morph of it shares and draws; methods keep a copy of the
// handle, so it need not outlive them.
struct MethodSetup {
  const MorphMesh& mesh;
  const GpuMesh& gpu;
  MethodOptions options = {};
  // auto: the weights the morph will mostly be drawn with, to predict its load (empty: every
  // target at weight 1).
  std::span<const float> typicalWeights = {};
};

// Where a method's morph work runs, for reports: what its cost consists of.
enum class MorphStage {
  Nothing,       // none
  Compute,       // compute passes recorded before the draw
  VertexShader,  // summed while drawing
  Host,          // on the CPU, in setWeights()
};

// One dense-attribute slot: which target, its weight, and where its records are.
struct AttributeSlot {
  std::uint32_t target = 0;
  float weight = 0.0f;
  VkBuffer buffer = VK_NULL_HANDLE;  // vertex buffer holding the target's records
  VkDeviceSize offset = 0;           // of the target's record for vertex 0
  float positionScale = 0.0f;        // weight * step * 32767: the snorm16 attribute's factor
  float normalScale = 0.0f;
};

// A method's own vertex stage (VertexInputs::Kind::Program), so that a method that morphs while
// drawing needs nothing from the renderer but this: a vertex shader written against the
// renderer's vertex interface (shaders/mesh_vertex_interface.glsl: the base at binding VERTICES
// and the uvs as for every kind, the push block, set 0, sm_emit_vertex()), which reads what else
// it needs from descriptor set SM_RENDER_PROGRAM_SET (1), owned by the method.
struct VertexProgram {
  std::span<const std::uint32_t> spirv;              // the vertex shader; its address keys the renderer's caches
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;  // set 1's layout; lives as long as the method
  VkDescriptorSet set = VK_NULL_HANDLE;              // set 1 for this morph's draw (the weights last set)
  // Optional: one uvec4 per vertex (R32G32B32A32_UINT, 16-byte stride) read as the vertex input at
  // SM_RENDER_LOCATION_PROGRAM (binding SM_RENDER_BINDING_PROGRAM): per-vertex data the vertex
  // input stage fetches for the shader (on lavapipe far cheaper than a fetch in the shader).
  VkBuffer vertexData = VK_NULL_HANDLE;
};

// What the renderer's vertex stage reads for one morphed mesh (bindings in
// shaders/render_interface.h).
struct VertexInputs {
  enum class Kind {
    Vertices,         // MorphVertex as they are (the base, or a method's morphed vertices)
    AddAccumulator,   // the base plus the sparse accumulator, decoded with the state's units
    AddAttributes,    // the base plus dense attribute slots times their weights
    Program,          // the base through the method's own vertex shader (`program`)
  };
  Kind kind = Kind::Vertices;
  VkBuffer vertices = VK_NULL_HANDLE;     // MorphVertex[vertexCount]
  VkBuffer accumulator = VK_NULL_HANDLE;  // AddAccumulator: packed sums, accumulatorStride uint64 a vertex
  std::uint32_t accumulatorStride = 0;
  VkBuffer state = VK_NULL_HANDLE;        // AddAccumulator: MorphState, read as a uniform block
  std::span<const AttributeSlot> slots;   // AddAttributes: the bound slots
  AttributeLayout attributeLayout = AttributeLayout::Classic;  // AddAttributes: how a slot's record is read
  const VertexProgram* program = nullptr;  // Program: the method's shader and set 1 (lives as long as the method)
  // Program, optional: the method's own index buffer, the mesh's triangles reordered so that the
  // first `plainIndexCount` indices are triangles no target moves. Those are drawn with the
  // renderer's plain vertex stage (the base as it is), the rest through the program: only the
  // vertices that can move pay for it. VK_NULL_HANDLE: the mesh's indices, all through it.
  VkBuffer splitIndices = VK_NULL_HANDLE;
  std::uint32_t plainIndexCount = 0;
  // Where each buffer's data starts (a batch member's region; multiples of 256 bytes).
  VkDeviceSize verticesOffset = 0;
  VkDeviceSize accumulatorOffset = 0;
  VkDeviceSize stateOffset = 0;
  // The vertices are skinned already (the finalized sparse path skins in its finalize pass):
  // the vertex stage must not skin them again. Otherwise a skinned item skins in the vertex stage.
  bool skinned = false;
};

// What a method reports about itself after setWeights(), for morphbench and the tools.
struct MethodReport {
  std::uint64_t deviceBytes = 0;  // device memory beyond the shared base mesh
  std::uint64_t hostBytes = 0;    // host memory its evaluation reads
  // Attribute-slot methods: targets bound, active ones left out, the device's slot count, and
  // whether the rig has more targets than slots (then only active targets are bound).
  std::uint32_t boundTargets = 0;
  std::uint32_t droppedTargets = 0;
  std::uint32_t slotLimit = 0;
  bool bindsActiveOnly = false;
};

class MeshMorph {
 public:
  virtual ~MeshMorph() = default;
  MeshMorph(const MeshMorph&) = delete;
  MeshMorph& operator=(const MeshMorph&) = delete;

  virtual std::string_view name() const = 0;
  virtual MorphStage stage() const = 0;

  // Checked (count, NaN/Inf) like MorphInstance::setWeights. The previous frame that used this
  // morph must have finished on the GPU.
  virtual void setWeights(std::span<const float> weights) = 0;
  // The morph's weights array itself, for engines that write weights straight from their
  // animation system, on the GPU or the host, with no per-target pass here: unchecked (the GPU
  // takes NaN/Inf as zero) and in effect for the next record(). Empty where a method needs the
  // host to see the weights (dense, cpu: use setWeights). Same rule as setWeights about the
  // previous frame; a later setWeights takes over again.
  virtual std::span<float> mappedWeights() { return {}; }
  // A skinned mesh's joint matrices this frame (world space), for methods that skin in their own
  // passes: the finalized sparse path, whose evaluator was made with the skin
  // (EvaluatorOptions::skin), skins in its finalize pass, and vertexInputs() then says so. The
  // other methods skin in the renderer's vertex stage (DrawItem::joints) and ignore this. Same
  // rule as setWeights about the previous frame.
  virtual void setJoints(std::span<const glm::mat4> /*joints*/) {}
  // Records the method's passes for the weights last set (nothing for methods that morph while
  // drawing, nor for weights that activate nothing), ending in a barrier to the vertex input and
  // vertex shader stages. Outside a render pass.
  virtual void record(VkCommandBuffer cmd) const = 0;
  // Morphs made together by createMorphs() may share their passes (the sparse method evaluates a
  // whole group in one batch): morphs with the same key record the same passes, so a renderer
  // records one of each key per frame (MeshRenderer::recordMorphs does). Alone: the morph itself.
  virtual const void* passGroup() const { return this; }
  virtual VertexInputs vertexInputs() const = 0;
  // Every vertex input vertexInputs() may give for some weights (the shader variants a method
  // switches between as weights change), so that MeshRenderer::prepare() makes all their
  // pipelines ahead and no frame of an animation compiles one. Default: the current one. What
  // they point at (slots, programs) lives in the morph until the next call.
  virtual std::vector<VertexInputs> vertexInputVariants() const { return {vertexInputs()}; }
  // The vertices this method draws for the weights last set, evaluated and read back (blocking,
  // on the device's queue), before any skinning: for tests, tools and morphbench's check against
  // the reference.
  virtual std::vector<MorphVertex> readBack() = 0;
  virtual MethodReport report() const = 0;
  // The bytes the morph reads and writes per frame with this many active deltas and targets of
  // this mesh: a model, explained in benchmarks/RESULTS.md.
  virtual std::uint64_t modelBytesPerFrame(std::uint64_t activeDeltas, std::uint32_t activeTargets) const = 0;

  const MeshGeometry& geometry() const { return geometry_; }

 protected:
  explicit MeshMorph(const MeshGeometry& geometry) : geometry_(geometry) {}

 private:
  MeshGeometry geometry_;
};

// The method table: each method's entry carries everything the library knows of it.
struct MethodInfo {
  std::string_view name;
  std::string_view summary;  // one line, for --help
  std::unique_ptr<MeshMorph> (*create)(const MethodSetup& setup);
  // Many morphs whose passes are recorded together (passGroup()); nullptr: each made by create.
  std::vector<std::unique_ptr<MeshMorph>> (*createGroup)(std::span<const MethodSetup> setups) = nullptr;
  // What the device must have enabled (beside what the renderer needs), checked before create.
  DeviceFeatures needs = {};
  MethodCostTraits cost = {};  // for auto
};

inline constexpr std::string_view kAutoMethod = "auto";

std::span<const MethodInfo> morphMethods();           // in the order listed above
const MethodInfo* findMorphMethod(std::string_view name);  // nullptr for an unknown name (and for auto)
// The methods' names; with `withAuto`, "auto" after them: what every tool's --method takes.
std::string morphMethodNames(std::string_view separator = ", ", bool withAuto = false);
bool isMorphMethodName(std::string_view name);  // a method's name, or auto
// Throws Error naming an unknown method and the known ones.
const MethodInfo& morphMethod(std::string_view name);
// The method `name` stands for with these setups: itself, or for auto the cheapest candidate by
// setups[0].options.costModel for the setups' loads together (their typicalWeights). Throws
// Error for an unknown name, or auto without a cost model.
std::string resolveMorphMethod(std::string_view name, std::span<const MethodSetup> setups);
// Both check what the method needs of the device first (an Error naming the method, the mesh and
// each missing feature), then make the morphs. auto is resolved as resolveMorphMethod() says.
std::unique_ptr<MeshMorph> createMorph(std::string_view method, const MethodSetup& setup);
// One morph per setup, in order, evaluated together where the method can (sparse: one MorphBatch
// for all: one compaction and one accumulate dispatch for a crowd or every primitive of an asset;
// setups beyond one batch's limits make several). Draw them with one MeshRenderer::recordMorphs.
std::vector<std::unique_ptr<MeshMorph>> createMorphs(std::string_view method, std::span<const MethodSetup> setups);

}  // namespace sparsemorph
