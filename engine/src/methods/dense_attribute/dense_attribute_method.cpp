// The `dense-attribute` method, the classic renderer's: dense deltas bound as vertex attributes
// and summed in the vertex shader, at most kDenseAttributeSlots targets (the largest |w| first).
#include "sparsemorph/methods/dense_compute/dense_morph.h"

#include <algorithm>
#include <cstring>

#include "dense_attribute_variants.h"
#include "dense_interface.h"
#include "render_interface.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {
namespace {

static_assert(SM_DENSE_ATTRIBUTE_FIRST_LOCATION == SM_RENDER_LOCATION_PROGRAM &&
              SM_DENSE_ATTRIBUTE_FIRST_BINDING == SM_RENDER_BINDING_PROGRAM);
static_assert(std::size(kDenseAttributeVertexShaders) == SM_DENSE_ATTRIBUTE_SLOTS &&
              std::size(kDensePackedVertexShaders) == SM_DENSE_ATTRIBUTE_SLOTS);

// Its vertex program's set 1 (shaders/methods/dense_attribute/): the bound slots' factors. Every
// morph's layout is defined alike: one pipeline per slot count draws them all.
constexpr std::string_view kName = "dense-attribute";
constexpr std::string_view kBindings[] = {"all", "active"};
constexpr std::string_view kLayouts[] = {"classic", "packed"};
constexpr MethodSetting kSettings[] = {
    {"binding", "all|active", "all: every target bound when they fit (the classic way); active: the nonzero ones"},
    {"layout", "classic|packed", "classic: two snorm16 attributes a target; packed: one uvec4"},
};
AttributeBinding bindingOf(const MethodSettings& mine) {
  return settingChoice(mine, kName, "binding", kBindings, 0) == 0 ? AttributeBinding::AllTargets : AttributeBinding::ActiveTargets;
}
AttributeLayout layoutOf(const MethodSettings& mine) {
  return settingChoice(mine, kName, "layout", kLayouts, 0) == 0 ? AttributeLayout::Classic : AttributeLayout::Packed;
}

constexpr std::uint64_t kDenseAttributeLayout = 0x44454e5345410001ull;  // "DENSEA" 1

// The program for `slots` bound slots in `layout`: slot i's records at binding FIRST + i, as two
// snorm16 vec4 attributes (classic) or one uvec4 (packed).
VertexProgram slotProgram(std::uint32_t slots, AttributeLayout layout, VkDescriptorSetLayout setLayout, VkDescriptorSet set) {
  const bool packed = layout == AttributeLayout::Packed;
  VertexProgram p;
  p.spirv = (packed ? kDensePackedVertexShaders : kDenseAttributeVertexShaders)[slots - 1];
  p.setLayout = setLayout;
  p.set = set;
  p.compatibleLayout = kDenseAttributeLayout;
  for (std::uint32_t i = 0; i < slots; ++i) {
    const std::uint32_t binding = SM_DENSE_ATTRIBUTE_FIRST_BINDING + i;
    p.bindings.push_back({binding, SM_DENSE_RECORD_BYTES, VK_VERTEX_INPUT_RATE_VERTEX});
    if (packed) {  // the whole record in one attribute (dense_interface.h)
      p.attributes.push_back({SM_DENSE_ATTRIBUTE_FIRST_LOCATION + i, binding, VK_FORMAT_R32G32B32A32_UINT, 0});
      continue;
    }
    const std::uint32_t location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION + 2 * i;
    p.attributes.push_back({location, binding, VK_FORMAT_R16G16B16A16_SNORM, 0});
    p.attributes.push_back({location + 1, binding, VK_FORMAT_R16G16B16A16_SNORM, 8});
  }
  return p;
}

class DenseAttributeMorph final : public MeshMorph {
 public:
  explicit DenseAttributeMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()),
        device_(s.gpu.device()),
        gpu_(s.gpu),
        binding_(bindingOf(s.settings(kName))),
        layout_(layoutOf(s.settings(kName))),
        targets_(s.mesh.targetCount()),
        dense_(s.gpu, s.mesh, DenseOptions{binding_, layout_ == AttributeLayout::Packed ? 1u : 2u}) {
    const VkDescriptorSetLayoutBinding binding{SM_DENSE_SET_SLOT_WEIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                               VK_SHADER_STAGE_VERTEX_BIT, nullptr};
    setLayout_ = vk::createDescriptorSetLayout(device_.device, {&binding, 1});
    slotWeights_ = vk::GpuBuffer(device_, sizeof(gpu::DenseSlotWeights), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                 vk::MemoryUse::PerFrame, "dense-attribute's slot weights");
    std::memset(slotWeights_.mapped(), 0, sizeof(gpu::DenseSlotWeights));
    slotWeights_.flush();
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    set_ = vk::allocateSingleSet(device_.device, setLayout_.get(), {&size, 1});
    const VkDescriptorBufferInfo info{slotWeights_.get(), 0, sizeof(gpu::DenseSlotWeights)};
    const vk::DescriptorWrite write{SM_DENSE_SET_SLOT_WEIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&info, 1}};
    vk::writeDescriptors(device_, set_.set, {&write, 1});
    for (std::uint32_t n = 1; n <= dense_.attributeSlotLimit(); ++n) {
      programs_.push_back(slotProgram(n, layout_, setLayout_.get(), set_.set));
    }
  }

  std::string_view name() const override { return "dense-attribute"; }
  MorphStage stage() const override { return MorphStage::VertexShader; }
  void setWeights(std::span<const float> weights) override {
    dense_.setWeights(weights);
    weights_.assign(weights.begin(), weights.end());
    const std::span<const AttributeSlot> slots = dense_.attributeSlots();
    gpu::DenseSlotWeights w{};
    buffers_.clear();
    offsets_.clear();
    for (std::size_t k = 0; k < slots.size() && k < 2 * SM_DENSE_SLOT_WEIGHT_VEC4S; ++k) {
      const auto lane = static_cast<glm::length_t>((k % 2) * 2);
      w.weight[k / 2][lane] = slots[k].positionScale;
      w.weight[k / 2][lane + 1] = slots[k].normalScale;
      buffers_.push_back(slots[k].buffer);
      offsets_.push_back(slots[k].offset);
    }
    std::memcpy(slotWeights_.mapped(), &w, sizeof w);
    slotWeights_.flush();
  }
  void record(VkCommandBuffer) const override {}  // the vertex shader does the work

  VertexInputs vertexInputs() const override {
    VertexInputs in{VertexInputs::Kind::Vertices, gpu_.baseVertexBuffer()};  // no slot bound: the base as it is
    if (buffers_.empty()) return in;
    in.kind = VertexInputs::Kind::Program;
    in.program = &programs_[buffers_.size() - 1];
    in.programBuffers = buffers_;
    in.programOffsets = offsets_;
    return in;
  }

  // One program per bound-slot count: as weights change, 1 to the slot limit may be bound (the
  // slots' contents are the draw's, not the pipeline's).
  std::vector<VertexInputs> vertexInputVariants() const override {
    std::vector<VertexInputs> out;
    for (const VertexProgram& p : programs_) {
      VertexInputs in{VertexInputs::Kind::Program, gpu_.baseVertexBuffer()};
      in.program = &p;
      out.push_back(in);
    }
    return out;
  }

  // The vertex shader's sum is stored nowhere. The same records, scales and order run through the
  // dense compute pass with only the bound targets' weights give what it drew.
  std::vector<MorphVertex> readBack() override {
    std::vector<float> bound(weights_.size(), 0.0f);
    for (const AttributeSlot& s : dense_.attributeSlots()) bound[s.target] = s.weight;
    const std::vector<float> set = weights_;
    dense_.setWeights(bound);
    vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { dense_.recordCompute(cmd); });
    std::vector<MorphVertex> out = dense_.readOutput();
    setWeights(set);
    return out;
  }

  MethodReport report() const override {
    MethodReport r;
    r.deviceBytes = dense_.deltaBytes();
    r.droppedTargets = dense_.droppedTargets();
    r.slotLimit = dense_.attributeSlotLimit();
    const bool activeOnly = binding_ == AttributeBinding::ActiveTargets || targets_ > r.slotLimit;
    r.details = {{"bound targets", double(dense_.attributeSlots().size())}, {"binds active only", activeOnly ? 1.0 : 0.0}};
    // One record per vertex and bound slot, fetched by the vertex stage.
    r.traffic.fixedBytes = std::uint64_t(geometry().vertexCount) * dense_.attributeSlots().size() * 16;
    return r;
  }

 private:
  GpuDevice device_;
  GpuMesh gpu_;
  AttributeBinding binding_;
  AttributeLayout layout_;
  std::uint32_t targets_;
  DenseMorphTargets dense_;
  std::vector<float> weights_;
  vk::DescriptorSetLayout setLayout_;
  vk::GpuBuffer slotWeights_;  // DenseSlotWeights of the weights last set (the vertex stage's uniform)
  vk::SingleDescriptorSet set_;
  std::vector<VertexProgram> programs_;  // index: bound slots - 1
  std::vector<VkBuffer> buffers_;        // the bound slots' records, this frame
  std::vector<VkDeviceSize> offsets_;
};

// The targets it binds: every target when they fit its slots (AllTargets), else the active ones.
double boundSlots(const MeshLoad& m, std::uint32_t slotLimit, const MethodSettings& settings) {
  const bool all = bindingOf(settings) == AttributeBinding::AllTargets && m.targets <= slotLimit;
  return all ? m.targets : std::min(m.activeTargets, slotLimit);
}

}  // namespace

MethodInfo denseAttributeMethod() {
  return {.name = "dense-attribute",
          .summary = "dense deltas as vertex attributes, summed in the vertex shader (the classic way)",
          .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<DenseAttributeMorph>(s); },
          .needs = denseFeatures(),  // its read-back runs the dense compute pass
          .storageBuffersPerStage = 2 + SM_DENSE_FEW_SEGMENTS,  // its compute pass at the least (dense_morph.cpp)
          .cost = {.role = AutoRole::Candidate,
                   .terms = {true, false, true, true},
                   .slotsPerVertex = boundSlots,
                   .calibrationSettings = {{"binding", "active"}}},
          .settings = kSettings};
}

}  // namespace sparsemorph
