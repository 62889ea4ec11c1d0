// MorphBatch: one compaction and one indirect accumulate for many members (morph_batch.h). A
// MorphInstance is a batch of one (morph_evaluator.cpp).
#include "sparsemorph/methods/sparse/morph_batch.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "methods/sparse/morph_batch_impl.h"
#include "methods/sparse/morph_state_info.h"
#include "morph/weights_check.h"
#include "skin_interface.h"
#include "sparsemorph/error.h"
#include "util/text_format.h"

namespace sparsemorph {

MorphBatch::MorphBatch(const GpuDevice& device, std::span<const MorphEvaluator* const> members,
                       const BatchOptions& options) {
  std::vector<Impl::Mesh> perMember;
  for (const MorphEvaluator* e : members) {
    if (!e) throw Error("morph batch: a null evaluator");
    perMember.push_back(e->shared_);
  }
  impl_ = std::make_unique<Impl>(device, std::move(perMember), options.finalizedOutput);
  const auto& limits = impl_->limits();
  impl_->maxGroupsX = limits.maxComputeWorkGroupCount[0];
  for (const auto& mesh : impl_->meshes) {
    if (mesh->options.maxWorkgroupsX) impl_->maxGroupsX = std::min(impl_->maxGroupsX, mesh->options.maxWorkgroupsX);
  }
}

MorphBatch::~MorphBatch() = default;
MorphBatch::MorphBatch(MorphBatch&&) noexcept = default;
MorphBatch& MorphBatch::operator=(MorphBatch&&) noexcept = default;

std::uint32_t MorphBatch::memberCount() const { return impl_->size(); }
std::uint32_t MorphBatch::vertexCount(std::uint32_t m) const { return impl_->meshes[impl_->member(m).mesh]->vertexCount; }
std::uint32_t MorphBatch::targetCount(std::uint32_t m) const { return impl_->member(m).gpu.targetCount; }

void MorphBatch::setWeights(std::uint32_t m, std::span<const float> weights) {
  impl_->member(m);  // range check
  Impl::Member& member = impl_->members[m];
  const MorphEvaluator::Shared& mesh = impl_->meshOf(m);
  detail::checkWeights(mesh.name + ": setWeights", mesh.targetCount(), weights,
                       [&](std::size_t i) { return mesh.targetNames[i]; });
  float* mapped = static_cast<float*>(impl_->weights.mapped()) + member.gpu.weightBase;
  if (!weights.empty()) std::memcpy(mapped, weights.data(), weights.size_bytes());
  // The compact pass's rule (morph_compact.comp activeWeight), on the host: O(targets), no GPU work.
  bool idle = true;
  for (std::size_t t = 0; t < weights.size() && idle; ++t) {
    idle = !(std::fabs(weights[t]) > member.gpu.threshold && mesh.storedDeltas[t] > 0);
  }
  member.idle = idle;
}

std::span<float> MorphBatch::mappedWeights(std::uint32_t m) {
  impl_->member(m);  // range check
  Impl::Member& member = impl_->members[m];
  member.idle = false;
  return {static_cast<float*>(impl_->weights.mapped()) + member.gpu.weightBase, member.gpu.targetCount};
}

std::span<const float> MorphBatch::weights(std::uint32_t m) const {
  const Impl::Member& member = impl_->member(m);
  return {static_cast<const float*>(impl_->weights.mapped()) + member.gpu.weightBase, member.gpu.targetCount};
}

bool MorphBatch::idle(std::uint32_t m) const { return impl_->member(m).idle; }
bool MorphBatch::idle() const {
  return std::all_of(impl_->members.begin(), impl_->members.end(), [](const Impl::Member& m) { return m.idle; });
}

void MorphBatch::setJointMatrices(std::uint32_t m, std::span<const glm::mat4> matrices) {
  impl_->member(m);  // range check
  Impl::Member& member = impl_->members[m];
  const MorphEvaluator::Shared& mesh = impl_->meshOf(m);
  if (!mesh.skinned()) throw Error(mesh.name + ": setJointMatrices on a mesh evaluated without a skin");
  if (matrices.size() < mesh.skinJoints) {
    throw Error(mesh.name + ": " + std::to_string(matrices.size()) + " joint matrices; its skin names " +
                std::to_string(mesh.skinJoints));
  }
  const auto used = matrices.first(mesh.skinJoints);
  for (std::size_t j = 0; j < used.size(); ++j) {
    const float* f = &used[j][0][0];
    if (!std::all_of(f, f + 16, [](float x) { return std::isfinite(x); })) {
      throw Error(mesh.name + ": joint matrix " + std::to_string(j) + " is not finite");
    }
  }
  char* at = static_cast<char*>(impl_->joints.mapped()) + member.jointOffset;
  const gpu::SkinHeader header{mesh.influencesPerVertex, mesh.skinJoints, 0, 0};
  std::memcpy(at, &header, sizeof header);
  if (!used.empty()) std::memcpy(at + sizeof header, used.data(), used.size_bytes());
  member.jointsSet = true;
}

bool MorphBatch::skinned(std::uint32_t m) const { return impl_->member(m).jointsSet; }

void MorphBatch::record(VkCommandBuffer cmd, const RecordOptions& options) const {
  const Impl& d = *impl_;
  if (options.finalize) d.requireOutput();

  // Whoever used the batch's buffers before must be done before they are overwritten, and no one
  // else: the previous evaluation (its fill and compute writes), the draws that read its results
  // (vertex input, vertex shader: reads, so an execution dependency) and copies out of them
  // (transfer). Not ALL_COMMANDS: the morph would wait for every earlier command of the queue
  // (docs/embedding.md, "Barriers"). Host writes of the weights are made visible by the submit.
  detail::memoryBarrier(cmd,
                        VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdFillBuffer(cmd, d.accumulator.get(), 0, VK_WHOLE_SIZE, 0);

  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.compactLayout, 0, 1, &d.compactSet, 0, nullptr);
  const gpu::CompactParams params{d.size(), d.maxGroupsX, rangeWorkgroupBits(d.size()), 0};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.compact);
  vkCmdPushConstants(cmd, d.compactLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof params, &params);
  vkCmdDispatch(cmd, d.size(), 1, 1);

  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_SHADER_READ_BIT |
                            VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.accumulate);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.accumulateLayout, 0, 1, &d.accumulateSet, 0, nullptr);
  vkCmdPushConstants(cmd, d.accumulateLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof params, &params);
  vkCmdDispatchIndirect(cmd, d.state.get(), 0);

  if (options.finalize) {
    detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    for (const Impl::Member& m : d.members) {
      const MorphEvaluator::Shared& mesh = *d.meshes[m.mesh];
      const std::vector<SparsePass>& passes = mesh.finalizePasses;  // disjoint outputs: no barrier between
      const gpu::FinalizeParams finalizeParams{mesh.vertexCount, options.skin && m.jointsSet ? 1u : 0u, 0, 0};
      const std::uint32_t groups = std::clamp<std::uint32_t>((mesh.vertexCount + SM_FINALIZE_WG_SIZE - 1) / SM_FINALIZE_WG_SIZE,
                                                             1, mesh.limits.maxComputeWorkGroupCount[0]);
      for (std::size_t p = 0; p < passes.size(); ++p) {
        const VkPipelineLayout own = mesh.layout(passes[p]).pipeline.get();
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p == 0 ? mesh.finalize.get() : mesh.finalizeTangents.get());
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, own, 0, 1, p == 0 ? &m.set : &m.tangentSet, 0, nullptr);
        vkCmdPushConstants(cmd, own, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof finalizeParams, &finalizeParams);
        vkCmdDispatch(cmd, groups, 1, 1);
      }
    }
  }
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, options.dstStageMask,
                        options.dstAccessMask);
}

VkBuffer MorphBatch::accumulatorBuffer() const { return impl_->accumulator.get(); }
VkDeviceSize MorphBatch::accumulatorOffset(std::uint32_t m) const { return impl_->member(m).accumOffset; }
std::uint32_t MorphBatch::accumulatorStride(std::uint32_t m) const { return impl_->meshOf(m).accumulatorStride(); }
VkBuffer MorphBatch::stateBuffer() const { return impl_->state.get(); }
VkDeviceSize MorphBatch::stateOffset(std::uint32_t m) const { return impl_->member(m).stateOffset; }
VkBuffer MorphBatch::outputVertexBuffer() const { return impl_->finalizedOutput ? impl_->output.get() : VK_NULL_HANDLE; }
VkDeviceSize MorphBatch::outputOffset(std::uint32_t m) const { return impl_->member(m).outputOffset; }
VkBuffer MorphBatch::outputTangentBuffer() const { return impl_->outputTangents.get(); }
VkDeviceSize MorphBatch::outputTangentOffset(std::uint32_t m) const { return impl_->member(m).tangentOffset; }

VkDeviceSize MorphBatch::deviceBytes() const {
  const Impl& d = *impl_;
  return d.weights.size() + d.memberTable.size() + d.targetTable.size() + d.active.size() + d.state.size() +
         d.ranges.size() + d.accumulator.size() + d.output.size() + d.outputTangents.size() + d.joints.size() +
         d.mergedRecords.size();
}

}  // namespace sparsemorph
