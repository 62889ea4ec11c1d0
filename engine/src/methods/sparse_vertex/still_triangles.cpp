#include "methods/sparse_vertex/still_triangles.h"

#include <algorithm>
#include <cstring>
#include <map>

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

TriangleGroups groupTriangles(std::span<const std::uint32_t> indices,
                              const std::function<TriangleGroups::Mask(std::uint32_t)>& maskOf) {
  TriangleGroups g;
  if (indices.empty() || indices.size() % 3 != 0) return g;
  const std::size_t triangles = indices.size() / 3;
  std::map<TriangleGroups::Mask, std::uint32_t> ids;
  g.groupOf.resize(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const TriangleGroups::Mask a = maskOf(indices[3 * t]), b = maskOf(indices[3 * t + 1]), c = maskOf(indices[3 * t + 2]);
    const TriangleGroups::Mask m{a[0] | b[0] | c[0], a[1] | b[1] | c[1], a[2] | b[2] | c[2]};
    std::uint32_t id = t > 0 ? g.groupOf[t - 1] : 0;  // neighbours mostly share their targets
    if (t == 0 || g.masks[id] != m) {
      const auto [it, added] = ids.try_emplace(m, static_cast<std::uint32_t>(g.masks.size()));
      if (added) {
        g.masks.push_back(m);
        g.sizes.push_back(0);
      }
      id = it->second;
    }
    g.groupOf[t] = id;
    g.sizes[id] += 3;
  }
  if (g.empty()) return {};
  g.indices.assign(indices.begin(), indices.end());
  return g;
}

std::uint32_t TriangleGroups::split(const Mask& active, std::uint32_t* out) const {
  std::vector<char> still(masks.size());
  std::uint32_t plain = 0;
  for (std::size_t i = 0; i < masks.size(); ++i) {
    still[i] = (masks[i][0] & active[0]) == 0 && (masks[i][1] & active[1]) == 0 && (masks[i][2] & active[2]) == 0;
    plain += still[i] ? sizes[i] : 0;
  }
  std::uint32_t* cursor[2] = {out + plain, out};  // moving, still
  for (std::size_t t = 0; t < groupOf.size(); ++t) {
    std::uint32_t*& to = cursor[still[groupOf[t]] ? 1 : 0];
    std::memcpy(to, &indices[3 * t], 12);
    to += 3;
  }
  return plain;
}

}  // namespace sparsemorph
