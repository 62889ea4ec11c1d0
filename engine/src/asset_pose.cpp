#include "sparsemorph/asset_pose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "gpu_buffer.h"
#include "sparsemorph/error.h"

namespace sparsemorph {
namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[128];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

}  // namespace

std::vector<std::vector<float>> resolveMeshWeights(const MorphAsset& asset, const PoseRequest& request) {
  std::vector<std::vector<float>> weights(asset.meshes.size());
  std::vector<int> nodeOf(asset.meshes.size(), -1);
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) weights[m] = asset.meshes[m].defaultWeights;
  for (std::size_t n = asset.nodes.size(); n-- > 0;) nodeOf[asset.nodes[n].mesh] = static_cast<int>(n);
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    if (nodeOf[m] >= 0) weights[m] = asset.nodes[static_cast<std::size_t>(nodeOf[m])].weights;
  }
  if (request.time) {
    if (asset.animations.empty()) throw Error(asset.source + ": --time given but the asset has no weight animation");
    std::size_t chosen = 0;
    if (!request.animation.empty()) {
      std::string names;
      chosen = asset.animations.size();
      for (std::size_t a = 0; a < asset.animations.size(); ++a) {
        if (asset.animations[a].name == request.animation) chosen = a;
        names += (names.empty() ? "" : ", ") + asset.animations[a].name;
      }
      if (chosen == asset.animations.size()) {
        throw Error(asset.source + ": no animation named '" + request.animation + "'; animations: " + names);
      }
    }
    if (!std::isfinite(*request.time)) throw Error(asset.source + ": the time must be finite");
    const auto perNode = sampleAnimation(asset, chosen, *request.time);
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      if (nodeOf[m] >= 0) weights[m] = perNode[static_cast<std::size_t>(nodeOf[m])];
    }
  }
  for (const auto& [name, value] : request.namedWeights) {
    if (!std::isfinite(value)) throw Error(asset.source + ": weight for '" + name + "' is not finite");
    bool found = false;
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      const auto& names = asset.meshes[m].targetNames;
      for (std::size_t t = 0; t < names.size(); ++t) {
        if (names[t] == name) {
          weights[m][t] = value;
          found = true;
        }
      }
    }
    if (!found) {
      std::string valid;
      for (const auto& mesh : asset.meshes) {
        for (const auto& n : mesh.targetNames) valid += (valid.empty() ? "" : ", ") + n;
      }
      throw Error(asset.source + ": no target named '" + name + "'; targets: " + (valid.empty() ? "(none)" : valid));
    }
  }
  for (const auto& [index, value] : request.indexedWeights) {
    if (!std::isfinite(value))
      throw Error(asset.source + ": weight for index " + std::to_string(index) + " is not finite");
    bool found = false;
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      if (index < weights[m].size()) {
        weights[m][index] = value;
        found = true;
      }
    }
    if (!found) throw Error(asset.source + ": no mesh has a target with index " + std::to_string(index));
  }
  return weights;
}

std::vector<std::vector<MorphVertex>> evaluateAssetPose(const GpuDevice& device, const MorphAsset& asset,
                                                        const std::vector<std::vector<float>>& meshWeights) {
  std::vector<std::vector<MorphVertex>> pose;
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
      MorphEvaluator evaluator(device, prim.geometry);
      MorphInstance instance = evaluator.createInstance();
      instance.setWeights(meshWeights.at(m));
      vk::submitOneShot(device, [&](VkCommandBuffer cmd) { instance.record(cmd); });
      pose.push_back(instance.readOutput());
    }
  }
  return pose;
}

namespace {

// Everything needed to render an asset in any pose: an evaluator per primitive, an instance per
// (node, primitive) (nodes may share meshes), and one renderer.
class PosedScene {
 public:
  PosedScene(const GpuDevice& device, const MorphAsset& asset, const RenderSettings& settings,
             MorphMethod method = MorphMethod::Sparse)
      : asset_(asset), renderer_(device, settings), method_(method) {
    nodes_ = asset.nodes;
    if (nodes_.empty()) {
      for (std::uint32_t m = 0; m < asset.meshes.size(); ++m) {
        AssetNode n;
        n.mesh = m;
        nodes_.push_back(n);
      }
    }
    evaluators_.resize(asset.meshes.size());
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      for (const AssetPrimitive& prim : asset.meshes[m].primitives) evaluators_[m].emplace_back(device, prim.geometry);
    }
    dense_.resize(asset.meshes.size());
    cpu_.resize(asset.meshes.size());
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
        dense_[m].push_back(usesDense() ? std::make_unique<DenseMorphTargets>(device, prim.geometry) : nullptr);
        cpu_[m].push_back(method == MorphMethod::Cpu ? std::make_unique<CpuMorphTargets>(device, prim.geometry)
                                                     : nullptr);
      }
    }
    for (const AssetNode& node : nodes_) {
      for (std::size_t p = 0; p < asset.meshes.at(node.mesh).primitives.size(); ++p) {
        instances_.push_back(evaluators_[node.mesh][p].createInstance());
      }
    }
    std::size_t next = 0;
    for (const AssetNode& node : nodes_) {
      const AssetMesh& mesh = asset.meshes[node.mesh];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        const int texture = mesh.primitives[p].baseColorTexture;
        items_.push_back({&evaluators_[node.mesh][p], &instances_[next++], node.world, mesh.primitives[p].baseColor,
                          texture >= 0 ? &asset.textures.at(static_cast<std::size_t>(texture)) : nullptr, method,
                          dense_[node.mesh][p].get(), cpu_[node.mesh][p].get()});
      }
    }
  }

  // Bounds of the scene posed with these per-mesh weights (conservative, world space).
  Bounds bounds(const std::vector<std::vector<float>>& meshWeights) const {
    Bounds b;
    for (const AssetNode& node : nodes_) {
      for (const AssetPrimitive& prim : asset_.meshes[node.mesh].primitives) {
        b.add(conservativeBounds(prim.geometry, meshWeights.at(node.mesh)).transformed(node.world));
      }
    }
    return b;
  }

  // Renders each node in turn when dense targets are shared by nodes with different weights.
  Image render(const std::vector<std::vector<float>>& meshWeights, const Bounds& framing) {
    std::size_t next = 0;
    dropped_ = 0;
    for (const AssetNode& node : nodes_) {
      for (std::size_t p = 0; p < asset_.meshes[node.mesh].primitives.size(); ++p) {
        instances_[next++].setWeights(meshWeights.at(node.mesh));
        if (usesDense()) {
          dense_[node.mesh][p]->setWeights(meshWeights.at(node.mesh));
          dropped_ = std::max(dropped_, dense_[node.mesh][p]->droppedTargets());
        }
        if (method_ == MorphMethod::Cpu) cpu_[node.mesh][p]->setWeights(meshWeights.at(node.mesh));
      }
    }
    return renderer_.render(items_, framing);
  }

  std::uint32_t droppedTargets() const { return dropped_; }

 private:
  bool usesDense() const { return method_ == MorphMethod::DenseCompute || method_ == MorphMethod::DenseAttribute; }

  const MorphAsset& asset_;
  OffscreenRenderer renderer_;
  std::vector<AssetNode> nodes_;
  std::vector<std::vector<MorphEvaluator>> evaluators_;
  std::vector<MorphInstance> instances_;
  std::vector<DrawItem> items_;
  MorphMethod method_;
  // Per mesh and primitive, for the methods that need them (else null).
  std::vector<std::vector<std::unique_ptr<DenseMorphTargets>>> dense_;
  std::vector<std::vector<std::unique_ptr<CpuMorphTargets>>> cpu_;
  std::uint32_t dropped_ = 0;
};

const char* findLabelFont() {
  for (const char* path : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
                           "/usr/share/fonts/dejavu/DejaVuSans.ttf"}) {
    if (std::filesystem::exists(path)) return path;
  }
  return nullptr;
}

}  // namespace

Image renderAssetPose(const GpuDevice& device, const MorphAsset& asset,
                      const std::vector<std::vector<float>>& meshWeights, const RenderSettings& settings,
                      MorphMethod method, std::uint32_t* droppedTargets) {
  PosedScene scene(device, asset, settings, method);
  Image image = scene.render(meshWeights, scene.bounds(meshWeights));
  if (droppedTargets) *droppedTargets = scene.droppedTargets();
  return image;
}

Image renderContactSheet(const GpuDevice& device, const MorphAsset& asset, const RenderSettings& tile,
                         std::uint32_t columns) {
  // The tiles: the base (all weights zero), then every target of every mesh at weight 1.
  std::vector<std::vector<float>> zero;
  for (const AssetMesh& mesh : asset.meshes) zero.emplace_back(mesh.targetNames.size(), 0.0f);
  std::vector<std::pair<std::string, std::vector<std::vector<float>>>> tiles = {{"base", zero}};
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (std::size_t t = 0; t < asset.meshes[m].targetNames.size(); ++t) {
      auto weights = zero;
      weights[m][t] = 1.0f;
      const std::string& name = asset.meshes[m].targetNames[t];
      tiles.emplace_back(asset.meshes.size() > 1 ? asset.meshes[m].name + ": " + name : name, std::move(weights));
    }
  }
  const auto count = static_cast<std::uint32_t>(tiles.size());
  if (columns == 0) columns = static_cast<std::uint32_t>(std::ceil(std::sqrt(static_cast<double>(count))));
  const std::uint32_t rows = (count + columns - 1) / columns;
  if (std::uint64_t(columns) * tile.width > 16384 || std::uint64_t(rows) * tile.height > 16384) {
    throw Error(asset.source + ": a contact sheet of " + std::to_string(count) + " tiles of " +
                std::to_string(tile.width) + "x" + std::to_string(tile.height) +
                " exceeds 16384 pixels; use a smaller --size");
  }
  const char* font = findLabelFont();
  if (!font) throw Error("the contact sheet labels need DejaVu Sans (Debian package fonts-dejavu-core)");

  PosedScene scene(device, asset, tile);
  Bounds framing;  // one camera for every tile, so that tiles compare
  for (const auto& [label, weights] : tiles) framing.add(scene.bounds(weights));
  Image sheet;
  sheet.width = columns * tile.width;
  sheet.height = rows * tile.height;
  sheet.rgba.resize(std::size_t(sheet.width) * sheet.height * 4);
  for (std::size_t p = 0; p < std::size_t(sheet.width) * sheet.height; ++p) {
    std::memcpy(&sheet.rgba[p * 4], &tile.background, sizeof(float) * 4);
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const Image image = scene.render(tiles[i].second, framing);
    const std::uint32_t x0 = (i % columns) * tile.width;
    const std::uint32_t y0 = (i / columns) * tile.height;
    for (std::uint32_t y = 0; y < tile.height; ++y) {
      std::memcpy(&sheet.rgba[((std::size_t(y0) + y) * sheet.width + x0) * 4],
                  &image.rgba[std::size_t(y) * tile.width * 4], std::size_t(tile.width) * 4 * sizeof(float));
    }
  }
  // Labels: white text with a shadow at the top left of each tile (OpenImageIO render_text).
  OIIO::ImageBuf buf(
      OIIO::ImageSpec(static_cast<int>(sheet.width), static_cast<int>(sheet.height), 4, OIIO::TypeDesc::FLOAT),
      sheet.rgba.data());
  const int fontSize = std::clamp(static_cast<int>(tile.height / 12), 9, 28);
  const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  for (std::uint32_t i = 0; i < count; ++i) {
    const int x = static_cast<int>((i % columns) * tile.width) + fontSize / 3;
    const int y = static_cast<int>((i / columns) * tile.height) + fontSize + fontSize / 4;
    if (!OIIO::ImageBufAlgo::render_text(buf, x, y, tiles[i].first, fontSize, font, white,
                                         OIIO::ImageBufAlgo::TextAlignX::Left, OIIO::ImageBufAlgo::TextAlignY::Baseline,
                                         1)) {
      throw Error("rendering the label '" + tiles[i].first + "' failed: " + buf.geterror());
    }
  }
  return sheet;
}

void writePoseObj(const MorphAsset& asset, const std::vector<std::vector<MorphVertex>>& pose, std::ostream& out) {
  out << "# baked by sparsemorph from " << asset.source << "\n";
  char line[160];
  std::size_t offset = 1;  // OBJ indices are 1-based and global
  std::size_t p = 0;
  for (const AssetMesh& mesh : asset.meshes) {
    for (const AssetPrimitive& prim : mesh.primitives) {
      const std::vector<MorphVertex>& verts = pose.at(p++);
      const MorphMesh& g = prim.geometry;
      out << "o mesh" << prim.mesh << "_prim" << prim.primitive << "\n";
      // glTF: the primitive's own vertices. OBJ set: one vertex per base `v` line (the first
      // vertex made from it; every vertex split from one `v` has the same morphed position).
      std::vector<std::uint32_t> order;
      std::vector<std::uint32_t> remap(verts.size());
      if (prim.sourcePositions.empty()) {
        for (std::uint32_t v = 0; v < verts.size(); ++v) order.push_back(remap[v] = v);
      } else {
        order.assign(prim.sourcePositionCount, UINT32_MAX);
        for (std::uint32_t r = 0; r < verts.size(); ++r) {
          const std::uint32_t v = prim.sourcePositions[r];
          if (order[v] == UINT32_MAX) order[v] = r;
          remap[r] = v;
        }
      }
      for (std::uint32_t r : order) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", verts[r].position[0], verts[r].position[1],
                      verts[r].position[2]);
        out << line;
      }
      for (std::uint32_t r : order) {
        std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", verts[r].normal[0], verts[r].normal[1],
                      verts[r].normal[2]);
        out << line;
      }
      const std::size_t corners = g.indices.empty() ? verts.size() / 3 * 3 : g.indices.size();
      for (std::size_t i = 0; i + 2 < corners; i += 3) {
        out << "f";
        for (int k = 0; k < 3; ++k) {
          const std::size_t r = g.indices.empty() ? i + k : g.indices[i + k];
          const std::size_t index = remap[r] + offset;
          out << ' ' << index << "//" << index;
        }
        out << "\n";
      }
      offset += order.size();
    }
  }
}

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
      for (std::size_t t = 0; t < g.targets.size(); ++t) {
        const std::size_t n = g.targets[t].deltas.size();
        s << "    target " << t << " '" << g.targets[t].name << "': " << n << " deltas ("
          << fmt("%.1f%%", 100.0 * static_cast<double>(n) / g.vertexCount()) << ")"
          << (prim.normalDeltasDerived.size() > t && prim.normalDeltasDerived[t] ? ", normal deltas derived" : "")
          << "\n";
      }
      sparseBytes += g.totalDeltaCount() * 16;
      denseBytes += std::uint64_t(g.vertexCount()) * g.targets.size() * 24;
    }
    if (!mesh.defaultWeights.empty()) {
      s << "  default weights:";
      for (float w : mesh.defaultWeights) s << ' ' << w;
      s << "\n";
    }
  }
  for (const WeightAnimation& a : asset.animations) {
    s << "animation '" << a.name << "': " << fmt("%.3g s to %.3g s", a.start, a.end) << ", " << a.tracks.size()
      << " weights track(s)";
    for (const WeightTrack& t : a.tracks) {
      s << (t.interpolation == Interpolation::Step     ? " STEP"
            : t.interpolation == Interpolation::Linear ? " LINEAR"
                                                       : " CUBICSPLINE")
        << " (" << t.times.size() << " keys)";
    }
    s << "\n";
  }
  s << "memory: sparse deltas " << vk::formatBytes(sparseBytes) << " (16 bytes each), dense fp32 position+normal "
    << vk::formatBytes(denseBytes);
  if (sparseBytes) s << fmt(" (%.1fx)", static_cast<double>(denseBytes) / static_cast<double>(sparseBytes));
  s << "\n";
  return s.str();
}

}  // namespace sparsemorph
