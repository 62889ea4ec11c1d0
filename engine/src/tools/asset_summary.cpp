// A readable summary of an asset: what --info prints.
#include "sparsemorph/tools/asset_summary.h"

#include <sstream>

#include "sparsemorph/morph/delta_pruning.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "morph/delta_encoding.h"
#include "morph/target_encoding.h"
#include "sparse_vertex_interface.h"
#include "util/text_format.h"

namespace sparsemorph {
namespace {

// How the sparse methods store the primitive's targets (morph/target_encoding.h) with each
// device class's default share: dense rows and sparse records.
std::string describeEncodings(const MorphMesh& g) {
  std::vector<detail::TargetQuantizers> q;
  for (const MorphTarget& t : g.targets) q.emplace_back(t, !g.tangents.empty());
  std::ostringstream s;
  s << "    encodings (dense rows / sparse records):";
  const struct {
    const char* name;
    VkPhysicalDeviceType type;
  } classes[] = {{"CPU devices", VK_PHYSICAL_DEVICE_TYPE_CPU}, {"GPUs", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU}};
  for (const auto& c : classes) {
    const double above = detail::defaultDenseAbove(c.type);
    const detail::EncodingPlan vertex = detail::planEncodings(g, q, above, SM_SV_MAX_DENSE);
    const detail::EncodingPlan compute = detail::planEncodings(g, q, above, UINT32_MAX, detail::kComputeMinFill);
    s << (c.type == VK_PHYSICAL_DEVICE_TYPE_CPU ? " " : "; ") << c.name << " (above "
      << util::formatNumbers("%.0f%%", 100.0 * above) << " of the vertices): sparse-vertex " << vertex.denseTargets << " / "
      << vertex.sparseTargets << ", sparse " << compute.denseTargets << " / " << compute.sparseTargets;
  }
  // sparse's records on GPUs: packed batches (EvaluatorOptions::records), their size per delta.
  const detail::EncodedDeltas packed = detail::encodeDeltas(
      g, std::uint64_t(1) << 40, SM_MAX_SEGMENTS, detail::defaultDenseAbove(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU), true);
  std::uint64_t deltas = 0;
  for (const MorphTarget& t : g.targets) deltas += t.deltas.size();
  if (packed.packed && deltas > 0) {
    s << "; sparse's packed records (GPUs): "
      << util::formatNumbers("%.1f", double(packed.denseBytes + packed.sparseBytes) / double(deltas))
      << " B a delta (plain: 16)";
  }
  s << "\n";
  return s.str();
}

}  // namespace

std::string describeAsset(const MorphAsset& asset) {
  std::ostringstream s;
  s << asset.source << "\n";
  std::uint64_t sparseBytes = 0;
  std::uint64_t denseBytes = 0;
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    const AssetMesh& mesh = asset.meshes[m];
    s << "mesh " << m << " '" << mesh.name << "': " << mesh.primitives.size() << " primitive(s), "
      << mesh.targetNames.size() << " target(s)\n";
    for (const AssetPrimitive& prim : mesh.primitives) {
      const MorphMesh& g = prim.geometry;
      s << "  primitive " << prim.primitive << ": " << g.vertexCount() << " vertices, "
        << (g.indices.empty() ? std::string("non-indexed") : std::to_string(g.indices.size() / 3) + " triangles")
        << (prim.normalsComputed ? ", normals computed" : "") << (g.tangents.empty() ? "" : ", tangents") << "\n";
      std::uint64_t stored = 0;
      for (std::size_t t = 0; t < g.targets.size(); ++t) {
        const std::size_t n = g.targets[t].deltas.size();
        const std::uint64_t kept = storedDeltaCount(g.targets[t], !g.tangents.empty());
        stored += kept;
        s << "    target " << t << " '" << g.targets[t].name << "': " << n << " deltas ("
          << util::formatNumbers("%.1f%%", 100.0 * static_cast<double>(n) / g.vertexCount()) << ")"
          << (prim.normalDeltasDerived.size() > t && prim.normalDeltasDerived[t] ? ", normal deltas derived" : "")
          << (kept < n ? ", " + std::to_string(n - kept) + " quantize to zero (not stored)" : std::string()) << "\n";
      }
      s << describeEncodings(g);
      sparseBytes += stored * deltaRecordBytes(g);
      denseBytes += std::uint64_t(g.vertexCount()) * g.targets.size() * 2 * sizeof(glm::vec3);
    }
    if (!mesh.defaultWeights.empty()) {
      s << "  default weights:";
      for (float w : mesh.defaultWeights) s << ' ' << w;
      s << "\n";
    }
  }
  for (const WeightAnimation& a : asset.animations) {
    s << "animation '" << a.name << "': " << util::formatNumbers("%.3g s to %.3g s", a.start, a.end) << ", " << a.tracks.size()
      << " weights track(s)";
    for (const WeightTrack& t : a.tracks) {
      s << (t.interpolation == Interpolation::Step     ? " STEP"
            : t.interpolation == Interpolation::Linear ? " LINEAR"
                                                       : " CUBICSPLINE")
        << " (" << t.times.size() << " keys)";
    }
    if (!a.nodeTracks.empty()) s << ", " << a.nodeTracks.size() << " node track(s)";
    s << "\n";
  }
  for (const AssetSkin& skin : asset.skins) {
    s << "skin '" << skin.name << "': " << skin.joints.size() << " joints\n";
  }
  for (const AssetExpression& e : asset.expressions) {
    s << "expression '" << e.name << "':";
    for (const AssetExpression::Bind& b : e.binds) {
      s << " " << asset.meshes[b.mesh].targetNames[b.target] << util::formatNumbers("*%.3g", b.weight);
    }
    s << (e.binds.empty() ? " (no binds)\n" : "\n");
  }
  s << "memory: sparse deltas " << util::formatBytes(sparseBytes) << ", dense fp32 position+normal "
    << util::formatBytes(denseBytes);
  if (sparseBytes) s << util::formatNumbers(" (%.1fx)", static_cast<double>(denseBytes) / static_cast<double>(sparseBytes));
  s << "\n";
  return s.str();
}

}  // namespace sparsemorph
