#pragma once
// MorphBatch's state (morph_batch.h): its members' regions of the shared buffers, laid out and
// checked by the batch rule's numbers (batch_rule.cpp), the records' plan, the descriptor sets.
// Shared by morph_batch.cpp (recording, setters) and morph_batch_readback.cpp (read-backs).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "methods/sparse/evaluator_shared.h"
#include "skin_interface.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/sparse/morph_batch.h"
#include "util/text_format.h"

namespace sparsemorph {

struct MorphBatch::Impl {
  using Mesh = std::shared_ptr<const MorphEvaluator::Shared>;
  struct Member {
    std::uint32_t mesh = 0;  // into meshes
    gpu::BatchMember gpu{};
    VkDeviceSize accumOffset = 0, accumBytes = 0, stateOffset = 0, outputOffset = 0, outputBytes = 0;
    VkDeviceSize tangentOffset = 0, tangentBytes = 0;
    VkDeviceSize jointOffset = 0, jointBytes = 0;  // skinned meshes: SkinHeader + matrices
    VkDescriptorSet set = VK_NULL_HANDLE;         // the finalize pass's view of this member
    VkDescriptorSet tangentSet = VK_NULL_HANDLE;  // the tangents' own finalize pass, where its mesh has one
    bool idle = true;                      // the weights start zeroed
    bool jointsSet = false;                // setJointMatrices was called: finalize skins
  };

  GpuDevice device{};
  std::vector<Mesh> meshes;  // distinct, in order of first appearance
  std::vector<Member> members;
  std::uint32_t maxGroupsX = 1;
  bool finalizedOutput = true;  // BatchOptions
  vk::GpuBuffer weights, memberTable, targetTable, active, state, ranges, accumulator, output, outputTangents;
  vk::GpuBuffer joints;  // host-visible: each skinned member's joint region (a placeholder without any)
  vk::BufferView memberTexels, ownTargetTexels;  // the tables as compact reads them (texels)
  vk::DescriptorPool pool;
  // Each pass's set (pass_layouts.h): compact and accumulate over the whole buffers, finalize one
  // per member (its regions), each with the layout of the pipeline that reads it.
  VkDescriptorSet compactSet = VK_NULL_HANDLE, accumulateSet = VK_NULL_HANDLE;
  VkPipelineLayout compactLayout = VK_NULL_HANDLE, accumulateLayout = VK_NULL_HANDLE;
  // The tangent-capable accumulate where some member has tangents; without tangents its
  // specialization compiles that path out.
  const MorphEvaluator::Shared* accumulateMesh = nullptr;  // whose layouts and pipelines it uses
  VkPipeline accumulate = VK_NULL_HANDLE;
  vk::Pipeline ownAccumulate;  // where that mesh's own pipeline reads the records the other way
  VkPipeline compact = VK_NULL_HANDLE;  // the first mesh's, or one that lists dense rows apart where another has them
  vk::Pipeline ownCompact;
  // Where accumulate reads the records: one texel view (the one mesh's single segment, or a copy
  // of every mesh's records in one buffer) or, past what one view holds, the storage segments.
  bool storageRecords = false;
  std::uint32_t segmentsUsed = 0;  // the delta array's segments over every mesh
  SparsePass recordsPass() const { return accumulatePassFor(storageRecords, segmentsUsed); }
  VkBufferView recordTexels = VK_NULL_HANDLE;
  vk::GpuBuffer mergedRecords;
  vk::BufferView mergedTexels;
  std::vector<std::uint32_t> meshTargetBase;  // each distinct mesh's first entry in ownTable

  const MorphEvaluator::Shared& meshOf(std::uint32_t m) const { return *meshes[members.at(m).mesh]; }
  const Member& member(std::uint32_t m) const {
    if (m >= members.size()) {
      throw Error("morph batch: member " + std::to_string(m) + " of " + std::to_string(members.size()));
    }
    return members[m];
  }

  Impl(const GpuDevice& d, std::vector<Mesh> perMember, bool withOutput) : device(d), finalizedOutput(withOutput) {
    if (perMember.empty()) throw Error("morph batch: no members");
    const VkPhysicalDeviceLimits& limits = perMember[0]->limits;
    if (perMember.size() > limits.maxComputeWorkGroupCount[0]) {
      throw Error("morph batch: " + std::to_string(perMember.size()) + " members; the device runs at most " +
                  std::to_string(limits.maxComputeWorkGroupCount[0]) + " (one compaction workgroup each)");
    }
    layOut(perMember);
    planRecords();
    allocate();
    choosePipelines();
    writeSets();
  }

  void choosePipelines() {
    const auto withTangents = std::find_if(meshes.begin(), meshes.end(), [](const Mesh& m) { return m->tangents; });
    const MorphEvaluator::Shared& chosen = withTangents != meshes.end() ? **withTangents : *meshes[0];
    const SparsePass records = recordsPass();
    requirePassFits(limits(), records, "morph batch of " + std::to_string(meshes.size()) + " meshes (split it into several batches)");
    accumulateMesh = &chosen;
    accumulateLayout = chosen.layout(records).pipeline.get();
    compactLayout = meshes[0]->layout(SparsePass::Compact).pipeline.get();
    const bool dense = std::any_of(meshes.begin(), meshes.end(), [](const Mesh& m) { return m->memory.denseTargets > 0; });
    const bool packed = std::any_of(meshes.begin(), meshes.end(), [](const Mesh& m) { return m->memory.packed; });
    if (chosen.accumulatePass() == records && (chosen.memory.denseTargets > 0) == dense &&
        chosen.memory.packed == packed) {
      accumulate = chosen.accumulate.get();
    } else {
      ownAccumulate = chosen.createAccumulate(records, dense, packed);
      accumulate = ownAccumulate.get();
    }
    if ((meshes[0]->memory.denseTargets > 0) != dense) ownCompact = meshes[0]->createCompact(dense);
    compact = ownCompact.get() ? ownCompact.get() : meshes[0]->compact.get();
  }

  // One mesh with deltas reads its one segment's texels; several are copied into one buffer
  // (32-byte aligned, their table entries rebased) where that fits every mesh's segment limit.
  // Otherwise, or where a mesh's records span several segments, accumulate reads storage buffers.
  void planRecords() {
    std::vector<std::uint32_t> withDeltas;
    for (std::uint32_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i]->memory.storedDeltas > 0) withDeltas.push_back(i);
    }
    recordTexels = meshes[0]->firstSegmentTexels.get();  // bound, never read, where no mesh has deltas
    if (withDeltas.empty()) return;
    storageRecords = std::any_of(withDeltas.begin(), withDeltas.end(), [&](std::uint32_t i) { return meshes[i]->recordsSpanSegments(); });
    if (storageRecords) return;
    if (withDeltas.size() == 1) {
      recordTexels = meshes[withDeltas[0]]->firstSegmentTexels.get();
      return;
    }
    VkDeviceSize limit = UINT64_MAX, total = 0;
    std::vector<VkDeviceSize> offsets;
    for (std::uint32_t i : withDeltas) {
      limit = std::min(limit, meshes[i]->texelBytes);
      total = (total + 31) / 32 * 32;
      offsets.push_back(total);
      total += meshes[i]->memory.deltaBytes;
    }
    if (total > limit) {
      storageRecords = true;
      return;
    }
    mergedRecords = vk::GpuBuffer(device, total, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  vk::MemoryUse::DeviceLocal, "morph batch records");
    vk::submitOneShot(device, [&](VkCommandBuffer cmd) {
      for (std::size_t k = 0; k < withDeltas.size(); ++k) {
        const VkBufferCopy region{0, offsets[k], meshes[withDeltas[k]]->memory.deltaBytes};
        vkCmdCopyBuffer(cmd, meshes[withDeltas[k]]->segments[0].get(), mergedRecords.get(), 1, &region);
      }
    });
    mergedTexels = vk::createBufferView(device, mergedRecords, VK_FORMAT_R32G32B32A32_UINT);
    recordTexels = mergedTexels.get();
    for (std::size_t k = 0; k < withDeltas.size(); ++k) {
      const MorphEvaluator::Shared& mesh = *meshes[withDeltas[k]];
      // Packed streams count uvec4 (16 bytes), as plain records do without tangents.
      const VkDeviceSize recordBytes = mesh.tangents ? SM_TANGENT_RECORD_BYTES : SM_RECORD_BYTES;
      const auto shift = static_cast<std::uint32_t>(offsets[k] / recordBytes);
      for (std::uint32_t t = 0; t < mesh.targetCount(); ++t) ownTable[meshTargetBase[withDeltas[k]] + t].firstDelta += shift;
    }
  }

  // Member regions and the batch target table (segments renumbered into one delta array).
  void layOut(const std::vector<Mesh>& perMember) {
    std::vector<std::uint32_t> targetBase, segmentBase;
    std::vector<gpu::TargetInfo> table;
    const bool single = perMember.size() == 1;
    std::uint32_t weightBase = 0, stateSlot = single ? 0 : 1;
    VkDeviceSize accum = 0, out = 0, tan = 0, joint = 0;
    std::uint64_t workgroups = 0;
    for (const Mesh& mesh : perMember) {
      if (mesh->device.device != perMember[0]->device.device) {
        throw Error("morph batch: " + mesh->name + " was uploaded to another device than " + perMember[0]->name);
      }
      auto found = std::find(meshes.begin(), meshes.end(), mesh);
      if (found == meshes.end()) {
        const bool hasDeltas = mesh->memory.storedDeltas > 0;
        targetBase.push_back(static_cast<std::uint32_t>(table.size()));
        meshTargetBase.push_back(targetBase.back());
        segmentBase.push_back(hasDeltas ? segmentsUsed : 0);
        for (gpu::TargetInfo info : mesh->table) {
          info.segment += segmentBase.back();
          table.push_back(info);
        }
        if (hasDeltas) segmentsUsed += static_cast<std::uint32_t>(mesh->segments.size());
        meshes.push_back(mesh);
        found = meshes.end() - 1;
      }
      if (mesh->kernels != perMember[0]->kernels) {
        throw Error("morph batch: " + mesh->name + " runs the sparse evaluator's " + sparseKernelsName(mesh->kernels) +
                    " build, " + perMember[0]->name + " the " + sparseKernelsName(perMember[0]->kernels) +
                    " build: one batch runs one (EvaluatorOptions::kernels)");
      }
      Member m;
      m.mesh = static_cast<std::uint32_t>(found - meshes.begin());
      m.gpu = {weightBase, targetBase[m.mesh], mesh->targetCount(),
               static_cast<std::uint32_t>(accum / mesh->accumulatorWordBytes()), stateSlot,
               mesh->tangents ? 1u : 0u, mesh->options.weightThreshold, mesh->memory.packed ? 1u : 0u};
      m.accumOffset = accum;
      m.accumBytes = accumulatorRegion(*mesh);
      workgroups += mesh->maxWorkgroups;
      m.stateOffset = VkDeviceSize(stateSlot) * SM_STATE_SLOT_BYTES;
      m.outputOffset = out;
      m.outputBytes = finalizedOutput ? alignRegion(VkDeviceSize(mesh->vertexCount) * sizeof(MorphVertex)) : 0;
      m.tangentOffset = tan;
      m.tangentBytes = finalizedOutput && mesh->tangents ? alignRegion(VkDeviceSize(mesh->vertexCount) * 16) : 0;
      m.jointOffset = joint;
      m.jointBytes = mesh->skinned() ? alignRegion(mesh->jointBytes()) : 0;
      joint += m.jointBytes;
      accum += m.accumBytes;
      out += m.outputBytes;
      tan += m.tangentBytes;
      weightBase += mesh->targetCount();
      ++stateSlot;
      members.push_back(m);
    }
    if (segmentsUsed > SM_MAX_SEGMENTS) {
      throw Error("morph batch: its " + std::to_string(meshes.size()) + " meshes hold " + std::to_string(segmentsUsed) +
                  " delta segments, one batch binds at most " + std::to_string(SM_MAX_SEGMENTS) +
                  ": split it into several batches");
    }
    if (!workgroupsFitCounter(*perMember[0], workgroups, perMember.size())) {
      throw Error("morph batch: " + std::to_string(perMember.size()) + " members may take " + std::to_string(workgroups) +
                  " accumulate workgroups, more than the 32-bit build's counter holds with " +
                  std::to_string(perMember.size()) + " ranges (2^" + std::to_string(rangeWorkgroupBits(perMember.size())) +
                  "): split it into several batches");
    }
    const std::uint64_t accumWords = accum / perMember[0]->accumulatorWordBytes();
    const VkDeviceSize range = limits().maxStorageBufferRange;
    if (accum > range || accumWords > UINT32_MAX || std::uint64_t(weightBase) * sizeof(gpu::ActiveTarget) > range) {
      throw Error("morph batch: " + std::to_string(members.size()) + " members need " + util::formatBytes(accum) +
                  " of accumulators in one storage-buffer binding; the device's maxStorageBufferRange is " +
                  util::formatBytes(range) + ": split it into several batches");
    }
    if (meshes.size() > 1) ownTable = std::move(table);
  }

  const VkPhysicalDeviceLimits& limits() const { return meshes[0]->limits; }

  void allocate() {
    const std::string name = members.size() == 1 ? meshes[0]->name : "morph batch";
    const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    const VkDeviceSize totalTargets = std::max<VkDeviceSize>(members.back().gpu.weightBase + meshOf(size() - 1).targetCount(), 1);
    weights = vk::GpuBuffer(device, totalTargets * sizeof(float), storage, vk::MemoryUse::PerFrame, name + " weights");
    if (!weights.hostVisible()) throw Error(name + ": the device offers no host-visible memory for weights");
    std::memset(weights.mapped(), 0, weights.size());
    std::vector<gpu::BatchMember> table;
    for (const Member& m : members) table.push_back(m.gpu);
    memberTable = upload(std::as_bytes(std::span(table)), name + " member table", VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    memberTexels = vk::createBufferView(device, memberTable, VK_FORMAT_R32G32B32A32_UINT);
    if (!ownTable.empty()) {
      targetTable = upload(std::as_bytes(std::span(ownTable)), name + " target table", VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
      ownTargetTexels = vk::createBufferView(device, targetTable, VK_FORMAT_R32G32B32A32_UINT);
    }
    active = vk::GpuBuffer(device, totalTargets * sizeof(gpu::ActiveTarget), storage, vk::MemoryUse::DeviceLocal,
                           name + " active-target list");
    // Uniform usage too: the renderer's vertex shader reads a member's units as a uniform block,
    // which lavapipe reads far more cheaply per vertex than a storage buffer.
    state = vk::GpuBuffer(device, VkDeviceSize(members.size() == 1 ? 1 : size() + 1) * SM_STATE_SLOT_BYTES,
                          storage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                          vk::MemoryUse::DeviceLocal, name + " morph state");
    // Zeroed: the range counter must start at zero (compact leaves it so after each evaluation).
    const std::vector<std::uint64_t> zeros((SM_RANGES_HEADER_BYTES + std::size_t(size()) * sizeof(gpu::WorkRange)) / 8, 0);
    ranges = upload(std::as_bytes(std::span(zeros)), name + " work ranges");
    const Member& last = members.back();
    accumulator = vk::GpuBuffer(device, last.accumOffset + last.accumBytes,
                                storage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                vk::MemoryUse::DeviceLocal, name + " accumulator");
    output = vk::GpuBuffer(device, std::max<VkDeviceSize>(last.outputOffset + last.outputBytes, 16), storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                           vk::MemoryUse::DeviceLocal, name + " finalized vertices");
    outputTangents = vk::GpuBuffer(device, std::max<VkDeviceSize>(last.tangentOffset + last.tangentBytes, 16),
                                   storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                                   name + " finalized tangents");
    joints = vk::GpuBuffer(device, std::max<VkDeviceSize>(last.jointOffset + last.jointBytes, 16),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryUse::PerFrame,
                           name + " joint matrices");  // a uniform where finalize reads it so (pass_layouts.h)
    if (!joints.hostVisible()) throw Error(name + ": the device offers no host-visible memory for joint matrices");
    std::memset(joints.mapped(), 0, joints.size());
    for (const Member& m : members) {  // jointCount 0: nothing is skinned until joints are set
      const gpu::SkinHeader header{meshes[m.mesh]->influencesPerVertex, 0, 0, 0};
      if (m.jointBytes) std::memcpy(static_cast<char*>(joints.mapped()) + m.jointOffset, &header, sizeof header);
    }
  }

  vk::GpuBuffer upload(std::span<const std::byte> bytes, const std::string& label, VkBufferUsageFlags more = 0) const {
    vk::GpuBuffer b(device, std::max<VkDeviceSize>(bytes.size(), 16),
                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | more, vk::MemoryUse::DeviceLocal,
                    label);
    b.upload(bytes, meshes[0]->options.uploadThroughStaging);
    return b;
  }

  // The compact and accumulate sets (whole buffers; accumulate reads state slot 0) and one
  // finalize set per member (its regions).
  void writeSets() {
    const SparsePass accumulatePass = recordsPass();
    std::vector<VkDescriptorPoolSize> sizes;
    addPoolSizes(sizes, SparsePass::Compact, 1);
    addPoolSizes(sizes, accumulatePass, 1);
    for (const Member& m : members) {
      for (SparsePass pass : meshes[m.mesh]->finalizePasses) addPoolSizes(sizes, pass, 1);
    }
    pool = vk::createDescriptorPool(device.device, 2 * size() + 2, sizes);
    constexpr VkDeviceSize whole = VK_WHOLE_SIZE;
    PassResources batch;
    batch.buffers[SM_BINDING_WEIGHTS] = vk::wholeRange(weights);
    batch.buffers[SM_BINDING_ACTIVE] = vk::wholeRange(active);
    batch.buffers[SM_BINDING_STATE] = vk::wholeRange(state);
    batch.buffers[SM_BINDING_RANGES] = vk::wholeRange(ranges);
    batch.buffers[SM_BINDING_ACCUM] = vk::wholeRange(accumulator);
    batch.texels[SM_BINDING_TARGETS] = ownTable.empty() ? meshes[0]->targetTexels.get() : ownTargetTexels.get();
    batch.texels[SM_BINDING_MEMBERS] = memberTexels.get();
    compactSet = vk::allocateSet(device.device, pool.get(), meshes[0]->layout(SparsePass::Compact).set.get());
    writePassSet(device, compactSet, SparsePass::Compact, batch);

    batch.buffers[SM_BINDING_STATE] = {state.get(), 0, SM_STATE_SLOT_BYTES};  // a uniform: slot 0 alone
    batch.texels[SM_BINDING_DELTA_TEXELS] = recordTexels;
    for (const auto& mesh : meshes) {
      if (mesh->memory.storedDeltas == 0) continue;
      for (const auto& s : mesh->segments) batch.segments.push_back(vk::wholeRange(s));
    }
    if (batch.segments.empty()) batch.segments.push_back(vk::wholeRange(meshes[0]->segments[0]));
    accumulateSet = vk::allocateSet(device.device, pool.get(), accumulateMesh->layout(accumulatePass).set.get());
    writePassSet(device, accumulateSet, accumulatePass, batch);

    for (Member& m : members) {
      const MorphEvaluator::Shared& mesh = *meshes[m.mesh];
      PassResources own;
      own.buffers[SM_BINDING_STATE] = {state.get(), m.stateOffset, SM_STATE_SLOT_BYTES};
      own.buffers[SM_BINDING_ACCUM] = {accumulator.get(), m.accumOffset, m.accumBytes};
      own.buffers[SM_BINDING_BASE] = {mesh.baseVertices, 0, whole};
      own.buffers[SM_BINDING_OUTPUT] = outputInfo(m);
      own.buffers[SM_BINDING_BASE_TANGENTS] = {mesh.baseTangents, 0, whole};
      own.buffers[SM_BINDING_OUTPUT_TANGENTS] =
          m.tangentBytes ? VkDescriptorBufferInfo{outputTangents.get(), m.tangentOffset, m.tangentBytes}
                         : vk::wholeRange(outputTangents);
      own.buffers[SM_BINDING_INFLUENCES] = {mesh.influences, 0, whole};
      own.buffers[SM_BINDING_JOINTS] = jointInfo(m);
      const std::vector<SparsePass>& passes = mesh.finalizePasses;
      m.set = vk::allocateSet(device.device, pool.get(), mesh.layout(passes[0]).set.get());
      writePassSet(device, m.set, passes[0], own);
      if (passes.size() > 1) {
        m.tangentSet = vk::allocateSet(device.device, pool.get(), mesh.layout(passes[1]).set.get());
        writePassSet(device, m.tangentSet, passes[1], own);
      }
    }
  }

  // A member's finalized vertices, or the 16-byte placeholder of a batch without (never written).
  VkDescriptorBufferInfo outputInfo(const Member& m) const {
    return m.outputBytes ? VkDescriptorBufferInfo{output.get(), m.outputOffset, m.outputBytes}
                         : vk::wholeRange(output);
  }
  void requireOutput() const {
    if (!finalizedOutput) throw Error("morph batch: made without finalized output (BatchOptions::finalizedOutput)");
  }

  VkDescriptorBufferInfo jointInfo(const Member& m) const {
    return m.jointBytes ? VkDescriptorBufferInfo{joints.get(), m.jointOffset, m.jointBytes}
                        : vk::wholeRange(joints);
  }

  std::uint32_t size() const { return static_cast<std::uint32_t>(members.size()); }

  std::vector<gpu::TargetInfo> ownTable;  // the concatenated table of a batch of several meshes
};

}  // namespace sparsemorph
