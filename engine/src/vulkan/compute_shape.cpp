// A compute shader's workgroup size and shared memory from its SPIR-V words (compute_shape.h).
// Opcodes, decorations and storage classes are the SPIR-V specification's numbers (section 3).
#include "vulkan/compute_shape.h"

#include <cstring>
#include <unordered_map>
#include <vector>

namespace sparsemorph::vk {
namespace {

enum Op : std::uint32_t {
  kOpExecutionMode = 16, kOpTypeBool = 20, kOpTypeInt = 21, kOpTypeFloat = 22, kOpTypeVector = 23,
  kOpTypeMatrix = 24, kOpTypeArray = 28, kOpTypeStruct = 30, kOpTypePointer = 32, kOpConstantTrue = 41,
  kOpConstantFalse = 42, kOpConstant = 43, kOpConstantComposite = 44, kOpSpecConstantTrue = 48,
  kOpSpecConstantFalse = 49, kOpSpecConstant = 50, kOpSpecConstantComposite = 51, kOpVariable = 59,
  kOpDecorate = 71, kOpExecutionModeId = 331,
};
constexpr std::uint32_t kDecorationSpecId = 1, kDecorationBuiltIn = 11, kBuiltInWorkgroupSize = 25;
constexpr std::uint32_t kModeLocalSize = 17, kModeLocalSizeId = 38, kStorageWorkgroup = 4;

struct Module {
  std::unordered_map<std::uint32_t, std::uint32_t> specIds;     // id -> SpecId
  std::unordered_map<std::uint32_t, std::uint32_t> scalars;     // constant id -> value (defaults)
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> composites;
  std::unordered_map<std::uint32_t, std::uint64_t> typeBytes;   // type id -> size
  std::unordered_map<std::uint32_t, std::uint32_t> pointee;     // Workgroup pointer type -> pointee
  std::uint32_t workgroupSizeId = 0;                            // the WorkgroupSize built-in
  std::array<std::uint32_t, 3> localSize{1, 1, 1};
  std::array<std::uint32_t, 3> localSizeIds{0, 0, 0};
  std::vector<std::uint32_t> sharedVariables;                   // their pointer types
};

std::uint32_t constantValue(const Module& m, std::uint32_t id, const VkSpecializationInfo* spec) {
  const auto found = m.specIds.find(id);
  if (found != m.specIds.end() && spec) {
    for (std::uint32_t e = 0; e < spec->mapEntryCount; ++e) {
      const VkSpecializationMapEntry& entry = spec->pMapEntries[e];
      if (entry.constantID != found->second || entry.size != 4 || entry.offset + 4 > spec->dataSize) continue;
      std::uint32_t v = 0;
      std::memcpy(&v, static_cast<const char*>(spec->pData) + entry.offset, 4);
      return v;
    }
  }
  const auto value = m.scalars.find(id);
  return value == m.scalars.end() ? 1u : value->second;
}

void readInstruction(Module& m, std::uint32_t op, std::span<const std::uint32_t> w) {
  const auto at = [&](std::size_t i) { return i < w.size() ? w[i] : 0u; };
  switch (op) {
    case kOpDecorate:
      if (at(1) == kDecorationSpecId) m.specIds[at(0)] = at(2);
      if (at(1) == kDecorationBuiltIn && at(2) == kBuiltInWorkgroupSize) m.workgroupSizeId = at(0);
      break;
    case kOpExecutionMode:
      if (at(1) == kModeLocalSize) m.localSize = {at(2), at(3), at(4)};
      break;
    case kOpExecutionModeId:
      if (at(1) == kModeLocalSizeId) m.localSizeIds = {at(2), at(3), at(4)};
      break;
    case kOpTypeBool: m.typeBytes[at(0)] = 4; break;
    case kOpTypeInt:
    case kOpTypeFloat: m.typeBytes[at(0)] = at(1) / 8; break;
    case kOpTypeVector:
    case kOpTypeMatrix: m.typeBytes[at(0)] = m.typeBytes[at(1)] * at(2); break;
    case kOpTypeArray: m.typeBytes[at(0)] = m.typeBytes[at(1)] * constantValue(m, at(2), nullptr); break;
    case kOpTypeStruct: {
      std::uint64_t bytes = 0;
      for (std::size_t i = 1; i < w.size(); ++i) bytes += m.typeBytes[w[i]];
      m.typeBytes[at(0)] = bytes;
      break;
    }
    case kOpTypePointer:
      if (at(1) == kStorageWorkgroup) m.pointee[at(0)] = at(2);
      break;
    case kOpConstant:
    case kOpSpecConstant: m.scalars[at(1)] = at(2); break;
    case kOpConstantTrue:
    case kOpSpecConstantTrue: m.scalars[at(1)] = 1; break;
    case kOpConstantFalse:
    case kOpSpecConstantFalse: m.scalars[at(1)] = 0; break;
    case kOpConstantComposite:
    case kOpSpecConstantComposite: m.composites[at(1)] = std::vector<std::uint32_t>(w.begin() + std::min<std::size_t>(2, w.size()), w.end()); break;
    case kOpVariable:
      if (at(2) == kStorageWorkgroup) m.sharedVariables.push_back(at(0));
      break;
    default: break;
  }
}

}  // namespace

ComputeShape computeShapeOf(std::span<const std::uint32_t> spirv, const VkSpecializationInfo* specialization) {
  Module m;
  for (std::size_t i = 5; i < spirv.size();) {
    const std::uint32_t count = spirv[i] >> 16, op = spirv[i] & 0xFFFFu;
    if (count == 0 || i + count > spirv.size()) break;
    readInstruction(m, op, spirv.subspan(i + 1, count - 1));
    i += count;
  }
  ComputeShape shape;
  shape.workgroupSize = m.localSize;
  const auto composite = m.composites.find(m.workgroupSizeId);
  if (m.workgroupSizeId && composite != m.composites.end() && composite->second.size() == 3) {
    for (int d = 0; d < 3; ++d) shape.workgroupSize[d] = constantValue(m, composite->second[d], specialization);
  } else if (m.localSizeIds[0]) {
    for (int d = 0; d < 3; ++d) shape.workgroupSize[d] = constantValue(m, m.localSizeIds[d], specialization);
  }
  for (const std::uint32_t pointer : m.sharedVariables) {
    const auto type = m.pointee.find(pointer);
    if (type != m.pointee.end()) shape.sharedBytes += m.typeBytes[type->second];
  }
  return shape;
}

}  // namespace sparsemorph::vk
