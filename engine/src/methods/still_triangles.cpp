#include "methods/still_triangles.h"

#include <vector>

namespace sparsemorph {

StillTriangles splitStillTriangles(const GpuDevice& device, std::span<const std::uint32_t> indices,
                                   const std::function<bool(std::uint32_t)>& moves, const std::string& label) {
  StillTriangles out;
  if (indices.empty() || indices.size() % 3 != 0) return out;
  std::vector<std::uint32_t> still, moving;
  for (std::size_t i = 0; i < indices.size(); i += 3) {
    const std::uint32_t* t = &indices[i];
    std::vector<std::uint32_t>& to = moves(t[0]) || moves(t[1]) || moves(t[2]) ? moving : still;
    to.insert(to.end(), t, t + 3);
  }
  if (still.empty() || moving.empty()) return out;
  out.plainIndexCount = static_cast<std::uint32_t>(still.size());
  out.indexCount = static_cast<std::uint32_t>(indices.size());
  still.insert(still.end(), moving.begin(), moving.end());
  out.indices = vk::GpuBuffer(device, still.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryUse::DeviceLocal, label + " split indices");
  out.indices.upload(std::as_bytes(std::span(still)));
  return out;
}

}  // namespace sparsemorph
