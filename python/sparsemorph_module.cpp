// The Python module's native part (`sparsemorph._sparsemorph`), over the public C++ API: a device,
// a loaded asset, a renderer whose images are the bytes morphrender writes, and posed vertices as
// --export-obj writes them. No global state: every object holds what it uses. The GIL is released
// while the GPU works. Bad input raises ValueError with the library's message (naming the file,
// target or field); a device failure raises RuntimeError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sparsemorph/sparsemorph.h>

namespace py = pybind11;
namespace sm = sparsemorph;

namespace {

// Input errors (loading, naming, shapes) as ValueError; the rest of the library's as RuntimeError.
template <typename F>
auto asValueError(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const sm::Error& e) {
    throw py::value_error(e.what());
  }
}

// Marks a device busy for one call that lets the GIL go: its queue takes one thread at a time
// (Vulkan's rule), so a call from another thread meanwhile is refused, saying why.
struct InUse {
  std::atomic<bool>& flag;
  explicit InUse(std::atomic<bool>& f) : flag(f) {
    if (flag.exchange(true)) {
      throw std::runtime_error("this Device is drawing on another thread: give each thread its own Device and Renderer");
    }
  }
  ~InUse() { flag = false; }
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;
};

struct Device {
  std::unique_ptr<sm::Context> context;
  std::atomic<bool> busy{false};
  explicit Device(const py::object& device) {
    sm::ContextOptions options;
    if (py::isinstance<py::int_>(device)) {
      options.deviceIndex = device.cast<int>();
    } else if (!device.is_none()) {
      options.deviceName = device.cast<std::string>();
    }
    context = std::make_unique<sm::Context>(options);
  }
  std::string name() const { return context->deviceName(); }
};

struct Asset {
  sm::MorphAsset asset;
  std::string path;
  // The names --weight takes, in --weight-index order: the mesh with the most targets (an index
  // sets that target of every mesh that has it).
  std::vector<std::string> targetNames() const {
    std::vector<std::string> names;
    for (const sm::AssetMesh& m : asset.meshes) {
      if (m.targetNames.size() > names.size()) names = m.targetNames;
    }
    return names;
  }
};

// weights: None, a dict of name -> value, or a 1-D array in target_names order; time and
// animation (a name or an index) as --time and --animation.
sm::PoseRequest poseRequest(const Asset& a, const py::object& weights, const py::object& time, const py::object& animation) {
  sm::PoseRequest pose;
  if (py::isinstance<py::dict>(weights)) {
    for (const auto& [name, value] : weights.cast<py::dict>()) {
      pose.namedWeights.emplace_back(py::str(name).cast<std::string>(), value.cast<float>());
    }
  } else if (!weights.is_none()) {
    const auto array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
    const std::size_t count = a.targetNames().size();
    if (!array || array.ndim() != 1 || std::size_t(array.shape(0)) != count) {
      throw py::value_error(a.path + ": weights: expected a dict of target names or " + std::to_string(count) +
                            " values in target_names order");
    }
    for (std::size_t i = 0; i < count; ++i) pose.indexedWeights.emplace_back(std::uint32_t(i), array.at(i));
  }
  if (!time.is_none()) pose.time = time.cast<float>();
  if (!animation.is_none()) {
    pose.animation = py::isinstance<py::int_>(animation) ? std::to_string(animation.cast<int>()) : animation.cast<std::string>();
    if (!pose.time) pose.time = 0.0f;
  }
  return pose;
}

// What saveImage writes to an 8-bit PNG: colour sRGB-encoded, alpha as is, each scaled by 255 and
// rounded half up (OpenImageIO's float to uint8 conversion).
py::array_t<std::uint8_t> toBytes(const sm::Image& image) {
  py::array_t<std::uint8_t> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)});
  std::uint8_t* bytes = out.mutable_data();
  for (std::size_t i = 0; i < image.rgba.size(); ++i) {
    const float v = i % 4 == 3 ? image.rgba[i] : sm::encodeSrgb(image.rgba[i]);
    bytes[i] = static_cast<std::uint8_t>(std::clamp(v * 255.0f + 0.5f, 0.0f, 255.0f));
  }
  return out;
}

sm::Image fromBytes(const py::object& image, const char* what) {
  const auto array = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(image);
  if (!array || array.ndim() != 3 || array.shape(2) != 4) {
    throw py::value_error(std::string(what) + ": expected a uint8 array of shape (H, W, 4)");
  }
  sm::Image out{std::uint32_t(array.shape(1)), std::uint32_t(array.shape(0)), std::vector<float>(std::size_t(array.size()))};
  const std::uint8_t* bytes = array.data();
  for (std::size_t i = 0; i < out.rgba.size(); ++i) {
    const float encoded = float(bytes[i]) / 255.0f;
    out.rgba[i] = i % 4 == 3 ? encoded : sm::decodeSrgb(encoded);
  }
  return out;
}

class Renderer {
 public:
  Renderer(py::object device, std::uint32_t width, std::uint32_t height, std::string method, const std::string& shading,
           std::uint32_t samples)
      : deviceObject_(std::move(device)), device_(deviceObject_.cast<Device*>()) {
    if (width == 0 || height == 0 || width > 16384 || height > 16384) {
      throw py::value_error("Renderer: width and height must be 1 to 16384");
    }
    if (samples != 1 && samples != 2 && samples != 4 && samples != 8) throw py::value_error("Renderer: samples must be 1, 2, 4 or 8");
    if (!sm::isMorphMethodName(method)) {
      throw py::value_error("Renderer: unknown method '" + method + "' (" + sm::morphMethodNames(", ", true) + ")");
    }
    if (shading != "lit" && shading != "normals" && shading != "heat") {
      throw py::value_error("Renderer: shading must be lit, normals or heat, not '" + shading + "'");
    }
    settings_.width = width;
    settings_.height = height;
    settings_.samples = samples;
    settings_.shading = shading == "lit" ? sm::Shading::Lit : shading == "heat" ? sm::Shading::Heat : sm::Shading::Normals;
    scene_.method = std::move(method);
  }

  py::array_t<std::uint8_t> render(const py::object& asset, const py::object& weights, const py::object& time,
                                   const py::object& animation, const py::object& camera) {
    const Asset& a = asset.cast<const Asset&>();
    const InUse inUse(device_->busy);  // the GIL is let go below: a second thread must not come in
    const sm::PoseRequest pose = poseRequest(a, weights, time, animation);
    const auto meshWeights = asValueError([&] { return sm::resolveMeshWeights(a.asset, pose); });
    const auto worlds = asValueError([&] { return sm::resolveNodeWorlds(a.asset, pose); });
    sm::RenderSettings settings = settings_;
    if (!camera.is_none()) settings.camera = cameraOf(camera);
    if (asset.ptr() != sceneAsset_.ptr()) {  // another asset: its own scene (the old one goes first)
      scenePosed_.reset();
      sceneAsset_ = asset;
    }
    sm::Image image;
    {
      py::gil_scoped_release release;
      // renderAssetPose's steps, with the scene and the target kept from the last call: the same
      // pixels, without building the asset's morphs and the target's pipelines every image.
      if (!scenePosed_) scenePosed_ = std::make_unique<sm::PosedScene>(device_->context->device(), a.asset, scene_);
      sm::PosedScene& scene = *scenePosed_;
      sm::OffscreenRenderer& target = targetFor(settings);
      scene.setWeights(meshWeights);
      scene.setNodeWorlds(worlds);
      image = target.render(scene.drawItems(), scene.bounds(meshWeights));
    }
    return toBytes(image);
  }

  std::uint32_t width() const { return settings_.width; }
  std::uint32_t height() const { return settings_.height; }
  const std::string& method() const { return scene_.method; }

 private:
  // (yaw, pitch[, distance[, fov]]) in degrees, as --camera; distance 0 frames the pose.
  static sm::Camera cameraOf(const py::object& camera) {
    const auto values = camera.cast<std::vector<float>>();
    if (values.size() < 2 || values.size() > 4) throw py::value_error("camera: expected (yaw, pitch[, distance[, fov]])");
    for (float v : values) {
      if (!std::isfinite(v)) throw py::value_error("camera: values must be finite");
    }
    sm::Camera c;
    c.yawDegrees = values[0];
    c.pitchDegrees = values[1];
    if (values.size() > 2) c.distance = values[2];
    if (values.size() > 3) c.fovDegrees = values[3];
    return c;
  }

  // The target of the last camera, kept while the camera stays.
  sm::OffscreenRenderer& targetFor(const sm::RenderSettings& settings) {
    const sm::Camera& c = settings.camera;
    if (!target_ || c.yawDegrees != targetCamera_.yawDegrees || c.pitchDegrees != targetCamera_.pitchDegrees ||
        c.distance != targetCamera_.distance || c.fovDegrees != targetCamera_.fovDegrees) {
      target_.reset();
      target_ = std::make_unique<sm::OffscreenRenderer>(device_->context->device(), settings);
      targetCamera_ = c;
    }
    return *target_;
  }

  py::object deviceObject_;  // keeps the device alive as long as the renderer
  Device* device_;
  sm::RenderSettings settings_;
  sm::SceneOptions scene_;
  py::object sceneAsset_;                     // the asset of the kept scene, kept alive with it
  std::unique_ptr<sm::PosedScene> scenePosed_;  // its morphs, set again each render
  std::unique_ptr<sm::OffscreenRenderer> target_;
  sm::Camera targetCamera_;
};

// Every drawn primitive posed, as --export-obj writes it: skinned primitives skinned in world
// space, the others mesh-local. A list of (positions, normals), float32 (V, 3) each.
py::list pose(const Asset& a, const py::object& weights, const py::object& time, const py::object& animation,
              py::object device) {
  const sm::PoseRequest request = poseRequest(a, weights, time, animation);
  const auto meshWeights = asValueError([&] { return sm::resolveMeshWeights(a.asset, request); });
  const auto worlds = asValueError([&] { return sm::resolveNodeWorlds(a.asset, request); });
  if (device.is_none()) device = py::cast(std::make_unique<Device>(py::none()));
  Device& d = device.cast<Device&>();
  const InUse inUse(d.busy);
  std::vector<std::vector<sm::MorphVertex>> posed;
  {
    py::gil_scoped_release release;
    posed = sm::evaluateAssetPose(d.context->device(), a.asset, meshWeights);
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

py::dict compare(const py::object& image, const py::object& golden, float threshold, double failFraction) {
  const sm::Image a = fromBytes(image, "compare: image");
  const sm::Image b = py::isinstance<py::str>(golden) || py::hasattr(golden, "__fspath__")
                          ? asValueError([&] { return sm::loadImage(py::str(golden).cast<std::string>()); })
                          : fromBytes(golden, "compare: golden");
  const sm::CompareResult r = sm::compareImages(a, b, {threshold, failFraction});
  py::dict out;
  out["passed"] = r.pass;
  out["mean_error"] = r.meanError;
  out["max_error"] = r.maxError;
  out["failing_pixels"] = r.failingPixels;
  out["pixels"] = r.pixels;
  out["summary"] = r.summary;
  return out;
}

}  // namespace

PYBIND11_MODULE(_sparsemorph, m) {
  m.doc() = "Blend shapes evaluated on the GPU from sparse deltas (the native part of sparsemorph)";
  py::class_<Device>(m, "Device")
      .def(py::init<const py::object&>(), py::arg("device") = py::none(),
           "lavapipe (the default), or a GPU by name substring or index, as --device")
      .def_property_readonly("name", &Device::name);
  py::class_<Asset>(m, "Asset")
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
      .def_property_readonly("vertex_count",
                             [](const Asset& a) {
                               std::size_t n = 0;
                               for (const auto& mesh : a.asset.meshes) {
                                 for (const auto& p : mesh.primitives) n += p.geometry.vertexCount();
                               }
                               return n;
                             })
      .def("pose", &pose, py::arg("weights") = py::none(), py::arg("time") = py::none(),
           py::arg("animation") = py::none(), py::arg("device") = py::none(),
           "every drawn primitive posed, as --export-obj writes it: a list of (positions, normals)");
  m.def(
      "load",
      [](const std::string& path, const std::optional<std::vector<std::string>>& targets) {
        std::vector<std::filesystem::path> objTargets;
        if (targets) objTargets.assign(targets->begin(), targets->end());
        return asValueError([&] { return Asset{sm::loadAsset(path, objTargets), path}; });
      },
      py::arg("path"), py::arg("targets") = py::none(),
      "a .gltf, .glb or .vrm, or a base .obj with its targets (a directory or a list of .obj files)");
  py::class_<Renderer>(m, "Renderer")
      .def(py::init<py::object, std::uint32_t, std::uint32_t, std::string, const std::string&, std::uint32_t>(),
           py::arg("device"), py::arg("width") = 512, py::arg("height") = 512, py::arg("method") = "sparse",
           py::arg("shading") = "lit", py::arg("samples") = 1)
      .def("render", &Renderer::render, py::arg("asset"), py::arg("weights") = py::none(), py::arg("time") = py::none(),
           py::arg("animation") = py::none(), py::arg("camera") = py::none(),
           "the asset posed and drawn: uint8 (H, W, 4), the bytes morphrender --out writes")
      .def_property_readonly("width", &Renderer::width)
      .def_property_readonly("height", &Renderer::height)
      .def_property_readonly("method", &Renderer::method);
  m.def("compare", &compare, py::arg("image"), py::arg("golden"), py::arg("threshold") = 2.5f / 255.0f,
        py::arg("fail_fraction") = 0.002, "morphrender --compare's rule: a dict with 'passed' and the errors");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sm::RequestError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const sm::Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
}
