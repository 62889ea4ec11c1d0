// VRM avatars' expressions: named sets of morph-target binds. VRM 1.0 (the VRMC_vrm extension,
// github.com/vrm-c/vrm-specification, specification/VRMC_vrm-1.0/expressions.md): `expressions`
// holds `preset` and `custom` maps of name -> {morphTargetBinds: [{node, index, weight 0..1}]}.
// VRM 0.x (the VRM extension, specification/0.0): `blendShapeMaster.blendShapeGroups` is a list
// of {name, presetName, binds: [{mesh, index, weight 0..100}]}.
#include <string>

#include "assets/gltf_scene.h"

namespace sparsemorph::gltf {
namespace {

int integer(const tinygltf::Value& object, const char* key) {
  if (!object.IsObject() || !object.Has(key)) return -1;
  const tinygltf::Value& v = object.Get(key);
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return static_cast<int>(v.Get<double>());
  return -1;
}

double number(const tinygltf::Value& object, const char* key, double fallback) {
  if (!object.IsObject() || !object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  return v.IsNumber() || v.IsInt() ? v.GetNumberAsDouble() : fallback;
}

struct Binder {
  const tinygltf::Model& model;
  const std::string& file;
  MorphAsset& asset;

  // Adds the bind, or a warning naming the expression when it points at nothing.
  void bind(AssetExpression& e, int mesh, int target, double weight) {
    if (mesh < 0 || static_cast<std::size_t>(mesh) >= asset.meshes.size() || target < 0 ||
        static_cast<std::size_t>(target) >= asset.meshes[static_cast<std::size_t>(mesh)].targetNames.size()) {
      asset.warnings.push_back(file + ": expression '" + e.name + "' binds mesh " + std::to_string(mesh) + " target " +
                               std::to_string(target) + ", which does not exist: skipped");
      return;
    }
    e.binds.push_back({static_cast<std::uint32_t>(mesh), static_cast<std::uint32_t>(target), static_cast<float>(weight)});
  }

  void vrm1(const tinygltf::Value& expressions) {
    for (const char* group : {"preset", "custom"}) {
      if (!expressions.IsObject() || !expressions.Has(group) || !expressions.Get(group).IsObject()) continue;
      const tinygltf::Value& map = expressions.Get(group);
      for (const std::string& name : map.Keys()) {
        AssetExpression e{name, {}};
        const tinygltf::Value& binds = map.Get(name).Get("morphTargetBinds");
        for (std::size_t b = 0; binds.IsArray() && b < binds.ArrayLen(); ++b) {
          const tinygltf::Value& bind = binds.Get(static_cast<int>(b));
          const int node = integer(bind, "node");
          const int mesh = node >= 0 && static_cast<std::size_t>(node) < model.nodes.size() ? model.nodes[static_cast<std::size_t>(node)].mesh : -1;
          this->bind(e, mesh, integer(bind, "index"), number(bind, "weight", 1.0));
        }
        asset.expressions.push_back(std::move(e));
      }
    }
  }

  void vrm0(const tinygltf::Value& master) {
    const tinygltf::Value& groups = master.Get("blendShapeGroups");
    for (std::size_t g = 0; groups.IsArray() && g < groups.ArrayLen(); ++g) {
      const tinygltf::Value& group = groups.Get(static_cast<int>(g));
      std::string name = group.Has("name") && group.Get("name").IsString() ? group.Get("name").Get<std::string>() : "";
      if (name.empty()) name = "expression_" + std::to_string(g);
      AssetExpression e{name, {}};
      const tinygltf::Value& binds = group.Get("binds");
      for (std::size_t b = 0; binds.IsArray() && b < binds.ArrayLen(); ++b) {
        const tinygltf::Value& bind = binds.Get(static_cast<int>(b));
        this->bind(e, integer(bind, "mesh"), integer(bind, "index"), number(bind, "weight", 100.0) / 100.0);
      }
      asset.expressions.push_back(std::move(e));
    }
  }
};

}  // namespace

void loadVrmExpressions(const tinygltf::Model& model, const std::string& file, MorphAsset& asset) {
  Binder binder{model, file, asset};
  if (const auto it = model.extensions.find("VRMC_vrm"); it != model.extensions.end() && it->second.Has("expressions")) {
    binder.vrm1(it->second.Get("expressions"));
  } else if (const auto old = model.extensions.find("VRM"); old != model.extensions.end()) {
    asset.front = glm::vec3(0.0f, 0.0f, -1.0f);  // VRM 0.x avatars face -Z
    if (old->second.Has("blendShapeMaster")) binder.vrm0(old->second.Get("blendShapeMaster"));
  }
}

}  // namespace sparsemorph::gltf
