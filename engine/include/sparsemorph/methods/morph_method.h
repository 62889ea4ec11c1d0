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
//   sparse           the GPU-driven sparse evaluator (methods/sparse/morph_evaluator.h)
//   sparse-vertex    the sparse deltas fetched in the vertex stage, active targets only, no
//                    compute pass (methods/sparse_vertex/, shaders/sparse_vertex_interface.h)
//   dense-compute    dense per-target deltas, a compute pass per vertex (methods/dense_compute/dense_morph.h)
//   dense-attribute  dense deltas as vertex attributes summed in the vertex shader (its own vertex program)
//   cpu              multi-threaded sparse accumulate on the CPU plus upload (methods/cpu/cpu_morph.h)
//   auto             not a method: the cheapest of the candidates for the mesh's load on this
//                    device, by its measured cost model (cost_model.h); every entry point takes it
// Adding a method: from outside the library, registerMorphMethod() and nothing else; in the
// library, its folder engine/src/methods/<name>/ defining `MethodInfo <name>Method()` (its
// factory, what it needs from the device, its cost traits), one line in the list of
// engine/src/methods/method_registry.cpp, its files in engine/CMakeLists.txt, and its shaders (if
// any) under shaders/methods/<name>/ with their lines in shaders/CMakeLists.txt. The renderer
// knows a morph only by its VertexInputs: vertices, or a method's own VertexProgram.
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/mat4x4.hpp>
#include <vulkan/vulkan.h>

#include "sparsemorph/methods/method_traits.h"
#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

struct CostModel;  // cost_model.h

// How morphs are made: each method's own settings, by method name, and auto's cost model.
struct MethodOptions {
  // Per method, its settings (MethodInfo::settings says which keys and values it takes), e.g.
  // {{"dense-attribute", {{"binding", "active"}}}, {"cpu", {{"threads", "4"}}}}. A method name
  // may carry settings too ("dense-attribute:layout=packed"): those win over these. A method
  // sees only its own; a key it does not take is an Error naming the method and the keys it takes.
  std::map<std::string, MethodSettings, std::less<>> settings;
  // auto: the device's cost model (loadOrCalibrateCostModel() in render/cost_calibration.h);
  // createMorphs("auto", ...) without one is an Error.
  const CostModel* costModel = nullptr;
};

// One setting a method takes, for checks, messages and --help.
struct MethodSetting {
  std::string_view key;
  std::string_view values;   // what it takes: "all|active", "an integer >= 0"
  std::string_view summary;  // one line
};

// A method's name and the settings written after it: "name" or "name:key=value,key=value".
struct MethodSpec {
  std::string name;
  MethodSettings settings;
};
// Throws Error naming the spec for an empty name, key or value, or a part without '='.
MethodSpec parseMethodSpec(std::string_view spec);
// The setting's value, or `fallback` where it is not set.
std::string_view settingOr(const MethodSettings& settings, std::string_view key, std::string_view fallback);
// The setting as the index of one of `choices` (`fallback` where unset), or as a number in
// [min, max] (`fallback` where unset). Either throws Error naming the method, the key, the value
// and what it takes.
std::size_t settingChoice(const MethodSettings& settings, std::string_view method, std::string_view key,
                          std::span<const std::string_view> choices, std::size_t fallback);
double settingNumber(const MethodSettings& settings, std::string_view method, std::string_view key, double fallback,
                     double min, double max);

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
  // A method's own settings (in `create`: what createMorph checked for it, the spec's included).
  const MethodSettings& settings(std::string_view method) const;
};

// Where a method's morph work runs, for reports: what its cost consists of.
enum class MorphStage {
  Nothing,       // none
  Compute,       // compute passes recorded before the draw
  VertexShader,  // summed while drawing
  Host,          // on the CPU, in setWeights()
};

// A method's own vertex stage, so that a method that morphs while drawing needs nothing from the
// renderer but this: a vertex shader written against the renderer's vertex interface
// (shaders/mesh_vertex_interface.glsl: the base at binding VERTICES and the uvs as for every
// morph, the push block, set 0, sm_emit_vertex()), which reads what else it needs from descriptor
// set SM_RENDER_PROGRAM_SET (1), owned by the method, and from vertex inputs of its own.
struct VertexProgram {
  std::span<const std::uint32_t> spirv;              // the vertex shader; its address keys the renderer's caches
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;  // set 1's layout; lives as long as the method
  VkDescriptorSet set = VK_NULL_HANDLE;              // set 1 for this morph's draw (the weights last set)
  // Programs whose set layouts are identically defined (Vulkan's rule for compatible pipeline
  // layouts) may say so with one nonzero id: the renderer then makes one pipeline for all of them
  // (a crowd or a whole asset of one method, whatever object made their layouts). 0: by handle.
  std::uint64_t compatibleLayout = 0;
  // The program's own vertex inputs, part of its pipeline: bindings numbered from
  // SM_RENDER_BINDING_PROGRAM, attribute locations from SM_RENDER_LOCATION_PROGRAM (checked
  // against the device's maxVertexInputBindings and maxVertexInputAttributes). Each binding's
  // buffer and offset for a draw come with VertexInputs::programBuffers, in the same order.
  std::vector<VkVertexInputBindingDescription> bindings;
  std::vector<VkVertexInputAttributeDescription> attributes;
  // The shader's specialization constants (constant_id, 32-bit value), ids from
  // SM_RENDER_SPEC_PROGRAM on (below are the renderer's): variants of one shader that keep its
  // interfaces, each its own pipeline.
  std::vector<std::pair<std::uint32_t, std::int32_t>> specialization;
  // Shorthand for the commonest input: one uvec4 per vertex (R32G32B32A32_UINT, 16-byte stride)
  // at SM_RENDER_LOCATION_PROGRAM, binding SM_RENDER_BINDING_PROGRAM, read from this buffer (on
  // lavapipe a vertex-input fetch is far cheaper than one in the shader). Not with `bindings`.
  VkBuffer vertexData = VK_NULL_HANDLE;
};

// What the renderer's vertex stage reads for one morphed mesh (bindings in
// shaders/render_interface.h): MorphVertex as they are (the base, or a method's morphed
// vertices), or the base through the method's own vertex program. The renderer knows no other.
struct VertexInputs {
  enum class Kind {
    Vertices,  // MorphVertex as they are
    Program,   // the base (at `vertices`) through `program`
  };
  Kind kind = Kind::Vertices;
  VkBuffer vertices = VK_NULL_HANDLE;  // MorphVertex[vertexCount]
  const VertexProgram* program = nullptr;  // Program: the method's shader and set 1 (lives as long as the method)
  // Program: a buffer and an offset per program->bindings entry, for this draw (they may change
  // with the weights, the pipeline does not).
  std::span<const VkBuffer> programBuffers;
  std::span<const VkDeviceSize> programOffsets;
  // Program, optional: the method's own index buffer, the mesh's triangles reordered so that the
  // first `plainIndexCount` indices are triangles no target moves. Those are drawn with the
  // renderer's plain vertex stage (the base as it is), the rest through the program: only the
  // vertices that can move pay for it. VK_NULL_HANDLE: the mesh's indices, all through it.
  VkBuffer splitIndices = VK_NULL_HANDLE;
  std::uint32_t plainIndexCount = 0;
  VkDeviceSize verticesOffset = 0;  // where the vertices start (a batch member's region)
  // The vertices are skinned already (the finalized sparse path skins in its finalize pass):
  // the vertex stage must not skin them again. Otherwise a skinned item skins in the vertex stage.
  bool skinned = false;
};

// The bytes a morph reads and writes per frame, as a model linear in the frame's load (each
// method's terms: docs/morphbench.md): morphbench divides it by the measured cost for an
// effective bandwidth (bytes_per_second).
struct FrameTraffic {
  std::uint64_t fixedBytes = 0;      // per frame whatever the weights (per-vertex reads and writes)
  std::uint64_t perActiveDelta = 0;  // per stored delta of an active target
  std::uint64_t perActiveTarget = 0;  // per active target (dense methods: a record per vertex)
  std::uint64_t bytes(std::uint64_t activeDeltas, std::uint32_t activeTargets) const {
    return fixedBytes + perActiveDelta * activeDeltas + perActiveTarget * activeTargets;
  }
};

// How a sparse method stores the mesh's targets, each in its cheapest encoding: dense rows (an
// entry per vertex of the target's vertex range, no indices) or sparse records (one per moved
// vertex). A target that moves no vertex is neither.
struct TargetEncodings {
  std::uint32_t denseTargets = 0;
  std::uint32_t sparseTargets = 0;
  std::uint64_t denseBytes = 0;
  std::uint64_t sparseBytes = 0;
};

// What a method reports about itself after setWeights(), for morphbench and the tools.
struct MethodReport {
  std::uint64_t deviceBytes = 0;  // device memory beyond the shared base mesh
  std::uint64_t hostBytes = 0;    // host memory its evaluation reads
  // A method with a capacity: the active targets it left out of what it draws (then not the pose
  // asked for), and the per-vertex slots it reads targets from, the cost model's slotsPerVertex
  // limit (0: no such limit).
  std::uint32_t droppedTargets = 0;
  std::uint32_t slotLimit = 0;
  // The method's own figures, by name, for reports (dense-attribute: "bound targets").
  std::vector<std::pair<std::string, double>> details;
  FrameTraffic traffic;  // zero: the method models none
  TargetEncodings encodings;  // methods that choose an encoding per target; zero elsewhere
  double detail(std::string_view name) const {  // 0 where the method gives none
    for (const auto& [key, value] : details) {
      if (key == name) return value;
    }
    return 0.0;
  }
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
  // Storage buffers one of its stages binds: a device whose maxPerStageDescriptorStorageBuffers
  // is lower refuses it when it is made, and auto and default never pick it there.
  std::uint32_t storageBuffersPerStage = 0;
  MethodCostTraits cost = {};  // for auto
  // The settings it takes (MethodOptions::settings), checked before create: any other is an Error.
  std::span<const MethodSetting> settings = {};
};

inline constexpr std::string_view kAutoMethod = "auto";
// What a tool or the Python module draws with when the user names no method: the first of
// kDefaultCandidates that the device and the meshes take (features and limits), each exact
// (never one that drops targets); createMorphs("default", ...) tries them in this order.
inline constexpr std::string_view kDefaultMethod = "default";
inline constexpr std::string_view kDefaultCandidates[] = {"sparse", "sparse-vertex", "dense-compute", "cpu"};

std::span<const MethodInfo> morphMethods();           // in the order listed above, then the registered ones
// Adds a method from outside the library (an engine's own, a test's) to the table, after the
// others: createMorph(s), every tool's --method, the scene, morphbench's code, auto's
// calibration and choice then take it by name. Its name must be new, not "auto", and free of
// spaces, ',', ':' and '='; `create` is required. Throws Error otherwise, or past 64 methods.
// Call it at start-up, before other threads look methods up (the table is not locked).
void registerMorphMethod(const MethodInfo& method);
const MethodInfo* findMorphMethod(std::string_view name);  // nullptr for an unknown name (and for auto)
// The methods' names; with `withAuto`, "auto" after them: what every tool's --method takes.
std::string morphMethodNames(std::string_view separator = ", ", bool withAuto = false);
// A method's name, or auto, with or without settings ("dense-attribute:layout=packed"); the
// settings themselves are checked when morphs are made.
bool isMorphMethodName(std::string_view name);
// Throws Error naming an unknown method and the known ones.
const MethodInfo& morphMethod(std::string_view name);
// The method `name` stands for with these setups: itself, or for auto the cheapest candidate by
// setups[0].options.costModel for the setups' loads together (their typicalWeights). Throws
// Error for an unknown name, or auto without a cost model.
std::string resolveMorphMethod(std::string_view spec, std::span<const MethodSetup> setups);
// Both check what the method needs of the device first (an Error naming the method, the mesh and
// each missing feature), then make the morphs. auto is resolved as resolveMorphMethod() says.
std::unique_ptr<MeshMorph> createMorph(std::string_view method, const MethodSetup& setup);
// One morph per setup, in order, evaluated together where the method can (sparse: one MorphBatch
// for all: one compaction and one accumulate dispatch for a crowd or every primitive of an asset;
// setups beyond one batch's limits make several). Draw them with one MeshRenderer::recordMorphs.
std::vector<std::unique_ptr<MeshMorph>> createMorphs(std::string_view method, std::span<const MethodSetup> setups);
// createMorphs("default", setups): the first candidate that is made, and in `refused` (when not
// null) why each before it was not ("sparse: ... needs ..."). Throws the first refusal when none is.
std::vector<std::unique_ptr<MeshMorph>> createDefaultMorphs(std::span<const MethodSetup> setups,
                                                            std::vector<std::string>* refused = nullptr);

}  // namespace sparsemorph
