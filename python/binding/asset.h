#pragma once
// sparsemorph.Asset and load(): a loaded asset, its names, and its poses as --export-obj writes them.
#include <string>
#include <vector>

#include "binding/common.h"

namespace sparsemorph_python {

struct Asset {
  sm::MorphAsset asset;
  std::string path;
  std::size_t vertexCount() const {  // every primitive's, in the file
    std::size_t n = 0;
    for (const sm::AssetMesh& mesh : asset.meshes) {
      for (const auto& p : mesh.primitives) n += p.geometry.vertexCount();
    }
    return n;
  }
  // The names --weight takes, in --weight-index order: the mesh with the most targets (an index
  // sets that target of every mesh that has it).
  std::vector<std::string> targetNames() const {
    std::vector<std::string> names;
    for (const sm::AssetMesh& m : asset.meshes) {
      if (m.targetNames.size() > names.size()) names = m.targetNames;
    }
    return names;
  }
  // A weight's name as the library knows it: itself where a target or expression has it, else
  // the one name it matches with case, separators and the side's spelling ignored (the rule of
  // weights_from, sparsemorph.conventions.match_name); else itself (the library's error, with
  // its did-you-mean, follows).
  std::string canonical(const std::string& name) const {
    if (names_.empty()) {
      for (const sm::AssetMesh& m : asset.meshes) names_.insert(names_.end(), m.targetNames.begin(), m.targetNames.end());
      for (const sm::AssetExpression& e : asset.expressions) names_.push_back(e.name);
    }
    if (std::find(names_.begin(), names_.end(), name) != names_.end()) return name;
    const py::object match = py::module_::import("sparsemorph.conventions").attr("match_name")(name, names_);
    return match.is_none() ? name : match.cast<std::string>();
  }
  mutable std::vector<std::string> names_ = {};  // every target and expression name, made on first use
};

// weights: None, a dict of name -> value, or a 1-D array in target_names order; time and
// animation (a name or an index) as --time and --animation.
sm::PoseRequest poseRequest(const Asset& a, const py::object& weights, const py::object& time, const py::object& animation);

void bindAsset(py::module_& m);

}  // namespace sparsemorph_python
