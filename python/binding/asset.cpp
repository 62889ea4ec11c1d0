#include "binding/asset.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include "binding/device.h"

namespace sparsemorph_python {

sm::PoseRequest poseRequest(const Asset& a, const py::object& weights, const py::object& time, const py::object& animation) {
  sm::PoseRequest pose;
  if (py::isinstance<py::dict>(weights)) {
    for (const auto& [name, value] : weights.cast<py::dict>()) {
      const std::string n = stringOf(name, "weights: a target's name");
      pose.namedWeights.emplace_back(a.canonical(n), weightOf(value, "weights: the value of '" + n + "'"));
    }
  } else if (py::isinstance<py::str>(weights) || (!weights.is_none() && PyNumber_Check(weights.ptr()) == 1 &&
                                                  PySequence_Check(weights.ptr()) != 1)) {
    throw py::type_error("weights: expected a dict of target names or a 1-D array, not " + typeName(weights));
  } else if (!weights.is_none()) {
    const auto array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
    const std::size_t count = a.targetNames().size();
    if (!array || array.ndim() != 1 || std::size_t(array.shape(0)) != count) {
      throw py::value_error(a.path + ": weights: expected a dict of target names or " + std::to_string(count) +
                            " values in target_names order");
    }
    for (std::size_t i = 0; i < count; ++i) pose.indexedWeights.emplace_back(std::uint32_t(i), array.at(i));
  }
  if (!time.is_none()) pose.time = float(numberOf(time, "time"));
  if (!animation.is_none()) {
    pose.animation = PyIndex_Check(animation.ptr()) == 1 && !PyBool_Check(animation.ptr())
                         ? std::to_string(integerOf(animation, "animation", 0, 1 << 30))
                         : stringOf(animation, "animation (a name or an index)");
    if (!pose.time) pose.time = 0.0f;
  }
  return pose;
}

namespace {

// Every drawn primitive posed, as --export-obj writes it: skinned primitives skinned in world
// space, the others mesh-local. A list of (positions, normals), float32 (V, 3) each.
py::list pose(const Asset& a, const py::object& weights, const py::object& time, const py::object& animation,
              py::object device) {
  const sm::PoseRequest request = poseRequest(a, weights, time, animation);
  const auto meshWeights = asValueError([&] { return sm::resolveMeshWeights(a.asset, request); });
  const auto worlds = asValueError([&] { return sm::resolveNodeWorlds(a.asset, request); });
  if (device.is_none()) device = py::cast(std::make_unique<Device>(py::none()));
  Device& d = device.cast<Device&>();
  d.live();
  const InUse inUse(d.busy);
  std::vector<std::vector<sm::MorphVertex>> posed;
  {
    py::gil_scoped_release release;
    posed = sm::evaluateAssetPose(d.live().device(), a.asset, meshWeights);
    sm::skinAssetPose(a.asset, posed, worlds);
  }
  py::list out;
  for (const auto& vertices : posed) {
    py::array_t<float> positions({py::ssize_t(vertices.size()), py::ssize_t(3)});
    py::array_t<float> normals({py::ssize_t(vertices.size()), py::ssize_t(3)});
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      std::memcpy(positions.mutable_data(py::ssize_t(v)), vertices[v].position, 12);
      std::memcpy(normals.mutable_data(py::ssize_t(v)), vertices[v].normal, 12);
    }
    out.append(py::make_tuple(positions, normals));
  }
  return out;
}

}  // namespace

void bindAsset(py::module_& m) {
  py::class_<Asset>(m, "Asset",
                    "A loaded glTF, GLB, VRM or OBJ target set (load()): its targets, expressions (VRM) and "
                    "animations by name, and pose() for the posed vertices of every drawn primitive.")
      .def_property_readonly("path", [](const Asset& a) { return a.path; })
      .def_property_readonly("target_names", &Asset::targetNames)
      .def_property_readonly("expressions",
                             [](const Asset& a) {
                               std::vector<std::string> names;
                               for (const auto& e : a.asset.expressions) names.push_back(e.name);
                               return names;
                             })
      .def_property_readonly("animations",
                             [](const Asset& a) {
                               std::vector<std::string> names;
                               for (const auto& anim : a.asset.animations) names.push_back(anim.name);
                               return names;
                             })
      .def_property_readonly("vertex_count", &Asset::vertexCount)
      .def("__repr__",
           [](const Asset& a) {
             return "<sparsemorph.Asset '" + a.path + "': " + std::to_string(a.targetNames().size()) + " targets, " +
                    std::to_string(a.asset.meshes.size()) + (a.asset.meshes.size() == 1 ? " mesh, " : " meshes, ") +
                    std::to_string(a.vertexCount()) + " vertices>";
           })
      .def("pose", &pose, py::arg("weights") = py::none(), py::kw_only(), py::arg("time") = py::none(),
           py::arg("animation") = py::none(), py::arg("device") = py::none(),
           "every drawn primitive posed, as --export-obj writes it: a list of (positions, normals)");
  m.def(
      "load",
      [](const std::filesystem::path& path, const py::object& targets) {
        // targets: one path (a directory of .obj files) or a list of them; str or os.PathLike.
        std::vector<std::filesystem::path> objTargets;
        const bool one = py::isinstance<py::str>(targets) || py::hasattr(targets, "__fspath__");
        if (one) objTargets.push_back(targets.cast<std::filesystem::path>());
        if (!one && !targets.is_none()) objTargets = targets.cast<std::vector<std::filesystem::path>>();
        objTargets.insert(objTargets.begin(), path);
        for (const std::filesystem::path& file : objTargets) requireFile(file);
        objTargets.erase(objTargets.begin());
        return asValueError([&] { return Asset{sm::loadAsset(path, objTargets), path.string()}; });
      },
      py::arg("path"), py::arg("targets") = py::none(),
      "a .gltf, .glb or .vrm, or a base .obj with its targets (a directory or a list of .obj files)");
}

}  // namespace sparsemorph_python
