// MorphBatch's blocking read-backs of one member (morph_batch.h), for tests and tools.
#include <cstring>

#include "methods/sparse/morph_batch_impl.h"
#include "methods/sparse/morph_state_info.h"

namespace sparsemorph {

namespace {
template <typename T>
std::vector<T> downloadAs(const vk::GpuBuffer& buffer, std::size_t count, VkDeviceSize offset) {
  const auto bytes = buffer.download(count * sizeof(T), offset);
  std::vector<T> out(count);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}
}  // namespace

std::vector<MorphVertex> MorphBatch::readOutput(std::uint32_t m) const {
  impl_->requireOutput();
  return downloadAs<MorphVertex>(impl_->output, vertexCount(m), outputOffset(m));
}

// In the packed uint64 form whichever build ran: the 32-bit builds' three step counts a sum are
// packed as the 64-bit build adds them (the same value within the accumulator's ranges).
std::vector<std::uint64_t> MorphBatch::readAccumulator(std::uint32_t m) const {
  const std::size_t sums = std::size_t(vertexCount(m)) * accumulatorStride(m);
  if (impl_->meshOf(m).accumulatorWordBytes() == 8) {
    return downloadAs<std::uint64_t>(impl_->accumulator, sums, accumulatorOffset(m));
  }
  const std::vector<std::int32_t> steps = downloadAs<std::int32_t>(impl_->accumulator, sums * 3, accumulatorOffset(m));
  std::vector<std::uint64_t> out(sums);
  for (std::size_t i = 0; i < sums; ++i) out[i] = gpu::sm_pack_accum(steps[3 * i], steps[3 * i + 1], steps[3 * i + 2]);
  return out;
}

SparseKernels MorphBatch::kernels() const { return impl_->meshes[0]->kernels; }
std::uint32_t MorphBatch::accumulatorSumBytes() const { return impl_->meshes[0]->accumulatorWordBytes(); }

std::vector<glm::vec4> MorphBatch::readOutputTangents(std::uint32_t m) const {
  impl_->requireOutput();
  if (!impl_->meshOf(m).tangents) return {};
  return downloadAs<glm::vec4>(impl_->outputTangents, vertexCount(m), outputTangentOffset(m));
}

MorphStateInfo MorphBatch::readState(std::uint32_t m) const {
  const VkDeviceSize offset = stateOffset(m);  // checks m
  return describeState(downloadAs<gpu::MorphState>(impl_->state, 1, offset)[0], impl_->meshOf(m).table);
}

}  // namespace sparsemorph
