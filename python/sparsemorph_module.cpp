// The Python module's native part (`sparsemorph._sparsemorph`), over the public C++ API: a device,
// a loaded asset, a renderer whose images are the bytes morphrender writes, and posed vertices as
// --export-obj writes them. No global state: every object holds what it uses. The GIL is released
// while the GPU works. Bad input raises ValueError with the library's message (naming the file,
// target or field); a device failure raises RuntimeError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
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

// A file the call reads: FileNotFoundError (errno ENOENT, the path as filename) where there is
// none, as Python's own open() says it; what is in a file that is there is the library's to check.
void requireFile(const std::filesystem::path& path) {
  std::error_code ignored;
  if (std::filesystem::exists(path, ignored)) return;
  const py::object error = py::module_::import("builtins").attr("FileNotFoundError")(
      ENOENT, path.string() + ": cannot open the file (no such file)", path.string());
  PyErr_SetObject(PyExc_FileNotFoundError, error.ptr());
  throw py::error_already_set();
}

std::string typeName(const py::handle& v) { return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(); }

// A Python number (int, float, a numpy scalar; not bool, str or None) as a double: TypeError
// naming `what` for anything else, ValueError for a value that is not finite.
double numberOf(const py::handle& v, const std::string& what) {
  if (v.is_none() || py::isinstance<py::str>(v) || py::isinstance<py::bytes>(v) || PyBool_Check(v.ptr()) ||
      PyNumber_Check(v.ptr()) != 1 || PySequence_Check(v.ptr()) == 1) {
    throw py::type_error(what + ": expected a number, not " + typeName(v));
  }
  const double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  if (!std::isfinite(d)) throw py::value_error(what + " is not finite");
  return d;
}

// A weight: a number within the library's bound (MeshLimits::maxAbsWeight).
float weightOf(const py::handle& v, const std::string& what) {
  const double d = numberOf(v, what);
  if (std::fabs(d) > double(sm::MeshLimits::maxAbsWeight)) {
    throw py::value_error(what + " is " + py::repr(v).cast<std::string>() + ", past the bound of |w| <= 1e6");
  }
  return float(d);
}

// An int (a numpy integer too; not bool) in [lo, hi]: TypeError or ValueError naming `what`.
std::int64_t integerOf(const py::handle& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
  if (PyBool_Check(v.ptr()) || PyIndex_Check(v.ptr()) != 1) {
    throw py::type_error(what + ": expected an int, not " + typeName(v));
  }
  const std::int64_t i = PyLong_AsLongLong(py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr())).ptr());
  if (PyErr_Occurred()) PyErr_Clear();
  if (i < lo || i > hi) {
    throw py::value_error(what + " must be " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " +
                          py::repr(v).cast<std::string>());
  }
  return i;
}

std::string stringOf(const py::handle& v, const std::string& what) {
  if (!py::isinstance<py::str>(v)) throw py::type_error(what + ": expected a str, not " + typeName(v));
  return v.cast<std::string>();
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

class Renderer;

struct Device {
  std::unique_ptr<sm::Context> context;
  std::atomic<bool> busy{false};
  std::vector<Renderer*> renderers;  // open on this device: closed with it
  // The device's context, or a clear error once close() has released it.
  sm::Context& live() const {
    if (!context) throw std::runtime_error("this Device was closed: make a new one");
    return *context;
  }
  void close();
  explicit Device(const py::object& device) {
    sm::ContextOptions options;
    if (py::isinstance<py::int_>(device)) {
      options.deviceIndex = device.cast<int>();
    } else if (!device.is_none()) {
      options.deviceName = device.cast<std::string>();
    }
    context = std::make_unique<sm::Context>(options);
  }
  std::string name() const { return live().deviceName(); }
};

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

// A batch's images (uint8 (B, H, W, 4)) and, when asked for, depth (float32 (B, H, W)) and mask
// (bool (B, H, W)), written while the GIL is let go: the arrays are made before.
struct BatchOutputs {
  py::array_t<std::uint8_t> color;
  py::array_t<float> depth;
  py::array_t<bool> mask;
  bool wantDepth = false, wantMask = false;
  // Their memory, taken while the GIL is held: write() runs without it.
  std::uint8_t* colorData = nullptr;
  float* depthData = nullptr;
  bool* maskData = nullptr;
  BatchOutputs(std::size_t count, std::uint32_t width, std::uint32_t height, bool withDepth, bool withMask)
      : color({py::ssize_t(count), py::ssize_t(height), py::ssize_t(width), py::ssize_t(4)}),
        wantDepth(withDepth),
        wantMask(withMask),
        colorData(color.mutable_data()) {
    if (withDepth) depth = py::array_t<float>({py::ssize_t(count), py::ssize_t(height), py::ssize_t(width)});
    if (withMask) mask = py::array_t<bool>({py::ssize_t(count), py::ssize_t(height), py::ssize_t(width)});
    if (withDepth) depthData = depth.mutable_data();
    if (withMask) maskData = mask.mutable_data();
  }
  void write(std::size_t row, const sm::FrameReadback& frame) {
    const std::size_t values = frame.rgbaHalf.size();
    sm::encodeSrgb8(frame.rgbaHalf, {colorData + row * values, values});
    const std::size_t pixels = frame.depth.size();
    if (wantDepth) std::memcpy(depthData + row * pixels, frame.depth.data(), pixels * sizeof(float));
    if (wantMask) {
      bool* covered = maskData + row * pixels;
      for (std::size_t i = 0; i < pixels; ++i) covered[i] = frame.depth[i] > 0.0f;
    }
  }
  // One image: (H, W, 4), or a tuple with its depth and mask where asked for; a batch keeps B.
  py::object result(bool single) const {
    const auto one = [&](const py::object& a) { return single ? a[py::int_(0)] : a; };
    if (!wantDepth && !wantMask) return one(color);
    py::list out;
    out.append(one(color));
    if (wantDepth) out.append(one(depth));
    if (wantMask) out.append(one(mask));
    return py::tuple(out);
  }
};

// One row of a batch, resolved before any GPU work: its weights, node worlds, camera and the
// bounds that camera frames.
using BatchRow = sm::AssetFrame;

// frame ("rest" or "pose") and look_at (None, a node or mesh name, or a point (x, y, z)).
sm::Framing framingOf(const py::object& frame, const py::object& lookAt) {
  sm::Framing f;
  const std::string mode = stringOf(frame, "frame");
  const auto m = sm::frameModeNamed(mode);
  if (!m) throw py::value_error("frame must be 'rest' (the asset at rest: only the mesh moves) or 'pose', not '" + mode + "'");
  f.mode = *m;
  if (lookAt.is_none()) return f;
  if (py::isinstance<py::str>(lookAt)) {
    f.lookAt = lookAt.cast<std::string>();
    if (f.lookAt.empty()) throw py::value_error("look_at: a node or mesh name, not ''");
    return f;
  }
  if (!py::isinstance<py::sequence>(lookAt) || py::len(lookAt) != 3) {
    throw py::type_error("look_at: expected a node or mesh name or a point (x, y, z), not " + typeName(lookAt));
  }
  const py::sequence xyz = lookAt.cast<py::sequence>();
  f.point = glm::vec3(float(numberOf(xyz[0], "look_at x")), float(numberOf(xyz[1], "look_at y")),
                      float(numberOf(xyz[2], "look_at z")));
  return f;
}

class Renderer {
 public:
  Renderer(py::object device, const py::object& widthObject, const py::object& heightObject, const py::object& methodObject,
           const py::object& shadingObject, const py::object& samplesObject)
      : deviceObject_(std::move(device)) {
    if (!py::isinstance<Device>(deviceObject_)) {
      throw py::type_error("Renderer: expected a sparsemorph.Device, not " + typeName(deviceObject_));
    }
    device_ = deviceObject_.cast<Device*>();
    device_->live();  // a closed device is refused here
    const auto width = std::uint32_t(integerOf(widthObject, "Renderer: width", 1, 16384));
    const auto height = std::uint32_t(integerOf(heightObject, "Renderer: height", 1, 16384));
    const auto samples = std::uint32_t(integerOf(samplesObject, "Renderer: samples", 1, 8));
    const std::string method = stringOf(methodObject, "Renderer: method");
    const std::string shading = stringOf(shadingObject, "Renderer: shading");
    if (samples != 1 && samples != 2 && samples != 4 && samples != 8) throw py::value_error("Renderer: samples must be 1, 2, 4 or 8");
    const auto mode = sm::shadingNamed(shading);
    if (!mode) throw py::value_error("Renderer: shading must be lit, normals or heat, not '" + shading + "'");
    sm::AssetRendererOptions options;
    options.render.width = width;
    options.render.height = height;
    options.render.samples = samples;
    options.render.shading = *mode;
    options.render.batchFrames = 0;  // sized by the read-back memory
    options.scene.method = method;
    renderer_ = asValueError([&] {
      return std::make_unique<sm::AssetRenderer>(device_->live().device(), options);
    });
    settings_ = renderer_->settings();
    device_->renderers.push_back(this);
  }
  ~Renderer() { close(); }
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Releases the GPU objects (scenes, targets, pipelines) now rather than at garbage collection;
  // any later call is a clear error. Closing twice is harmless.
  void close() {
    if (!renderer_) return;
    renderer_.reset();
    drawnAsset_ = py::none();
    std::erase(device_->renderers, this);
  }
  bool closed() const { return !renderer_; }
  sm::AssetRenderer& live() const {
    if (!renderer_) throw std::runtime_error("this Renderer was closed: make a new one");
    return *renderer_;
  }
  std::string repr() const {
    if (!renderer_) return "<sparsemorph.Renderer (closed)>";
    return "<sparsemorph.Renderer " + std::to_string(settings_.width) + "x" + std::to_string(settings_.height) + " " +
           renderer_->method() + (settings_.samples > 1 ? " " + std::to_string(settings_.samples) + "x MSAA" : "") +
           " on '" + device_->live().deviceName() + "'>";
  }

  py::object render(const py::object& asset, const py::object& weights, const py::object& time,
                    const py::object& animation, const py::object& camera, const py::object& frame,
                    const py::object& lookAt, bool depth, bool mask) {
    const Asset& a = assetOf(asset);
    live();
    const InUse inUse(device_->busy);  // the GIL is let go below: a second thread must not come in
    const sm::Framing framing = framingOf(frame, lookAt);
    std::vector<BatchRow> rows(1);
    rows[0] = rowOf(asset, poseRequest(a, weights, time, animation), camera, framing);
    BatchOutputs out(1, settings_.width, settings_.height, depth, mask);
    draw(asset, rows, out);
    return out.result(true);
  }

  // weights: a (B, K) array in target_names order, or a sequence of what render() takes;
  // cameras: None, one camera for every row, or one per row.
  py::object renderBatch(const py::object& asset, const py::object& weights, const py::object& cameras,
                         const py::object& time, const py::object& animation, const py::object& frame,
                         const py::object& lookAt, bool depth, bool mask) {
    const Asset& a = assetOf(asset);
    live();
    const InUse inUse(device_->busy);
    const sm::Framing framing = framingOf(frame, lookAt);
    const bool oneCamera = cameras.is_none() || isCamera(cameras);
    const bool oneTime = time.is_none() || !py::isinstance<py::sequence>(time);
    // Without weights, a row per time (or per camera): an animation, or a turntable, at its defaults.
    const std::vector<py::object> poses =
        !weights.is_none() ? batchPoses(a, weights)
                           : std::vector<py::object>(!oneTime ? py::len(time) : !oneCamera ? py::len(cameras) : 1, py::none());
    const auto perRow = [&](const py::object& values, const char* what) {
      if (py::len(values) != poses.size()) {
        throw py::value_error(std::string(what) + ": " + std::to_string(py::len(values)) + " " + what + " for " +
                              std::to_string(poses.size()) + " rows (give one, or one per row)");
      }
    };
    if (!oneCamera) perRow(cameras, "cameras");
    if (!oneTime) perRow(time, "times");
    std::vector<BatchRow> rows;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const py::object rowTime = oneTime ? time : py::object(time[py::int_(i)]);
      rows.push_back(rowOf(asset, poseRequest(a, poses[i], rowTime, animation),
                           oneCamera ? cameras : py::object(cameras[py::int_(i)]), framing));
    }
    BatchOutputs out(rows.size(), settings_.width, settings_.height, depth, mask);
    draw(asset, rows, out);
    return out.result(false);
  }

  // The matrices render() draws this pose with: world -> view (right-handed, looking down -z) and
  // view -> Vulkan clip space (y down, depth 0 to 1), float32 (4, 4) each, for column vectors.
  py::tuple cameraMatrices(const py::object& asset, const py::object& weights, const py::object& time,
                           const py::object& animation, const py::object& camera, const py::object& frame,
                           const py::object& lookAt) {
    const Asset& a = assetOf(asset);
    const BatchRow row = rowOf(asset, poseRequest(a, weights, time, animation), camera, framingOf(frame, lookAt));
    const float aspect = float(settings_.width) / float(settings_.height);
    const sm::CameraMatrices m = sm::frameCamera(row.camera, row.framing, aspect);
    const auto toArray = [](const glm::mat4& matrix) {
      py::array_t<float> out({4, 4});
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) *out.mutable_data(r, c) = matrix[c][r];  // glm is column-major
      }
      return out;
    };
    return py::make_tuple(toArray(m.view), toArray(m.projection));
  }

  std::uint32_t width() const { return settings_.width; }
  std::uint32_t height() const { return settings_.height; }
  const std::string& method() const { return live().method(); }
  std::uint32_t batchFrames() const { return settings_.batchFrames; }

 private:

  static bool isCamera(const py::object& o) {
    if (!py::isinstance<py::sequence>(o) || py::isinstance<py::str>(o)) return false;
    const py::sequence s = o.cast<py::sequence>();
    if (s.size() == 0) return false;
    const py::object first = s[0];  // a number (numpy scalars too), not a row: one camera
    return PyNumber_Check(first.ptr()) == 1 && PySequence_Check(first.ptr()) == 0;
  }

  // The rows of a batch: each row of a 2-D array, or each item of a sequence (dicts, 1-D arrays).
  static std::vector<py::object> batchPoses(const Asset& a, const py::object& weights) {
    std::vector<py::object> rows;
    if (py::isinstance<py::array>(weights)) {
      const auto array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
      const std::size_t count = a.targetNames().size();
      if (!array || array.ndim() != 2 || std::size_t(array.shape(1)) != count) {
        throw py::value_error(a.path + ": weights: expected a (B, " + std::to_string(count) +
                              ") array, one row per image in target_names order");
      }
      for (py::ssize_t i = 0; i < array.shape(0); ++i) rows.push_back(array[py::int_(i)]);
    } else if (py::isinstance<py::sequence>(weights) && !py::isinstance<py::str>(weights)) {
      for (const py::handle row : weights) rows.push_back(py::reinterpret_borrow<py::object>(row));
    } else {
      throw py::value_error(a.path + ": weights: expected a (B, K) array or a list of weights, one per image");
    }
    return rows;
  }

  static const Asset& assetOf(const py::object& asset) {
    if (!py::isinstance<Asset>(asset)) {
      throw py::type_error("expected a sparsemorph.Asset (sparsemorph.load), not " + typeName(asset));
    }
    return asset.cast<const Asset&>();
  }

  BatchRow rowOf(const py::object& asset, const sm::PoseRequest& pose, const py::object& camera,
                 const sm::Framing& framing) {
    const Asset& a = asset.cast<const Asset&>();
    BatchRow row;
    row.meshWeights = asValueError([&] { return sm::resolveMeshWeights(a.asset, pose); });
    row.nodeWorlds = asValueError([&] { return sm::resolveNodeWorlds(a.asset, pose); });
    row.camera = sm::facingFront(a.asset, camera.is_none() ? settings_.camera : cameraOf(camera));
    row.framing = framingFor(asset, pose, framing);
    return row;
  }

  // What a row's camera frames. At rest the bounds are the same for every pose of an asset (and
  // of an animation): worked out once and kept for the asset last drawn.
  sm::Bounds framingFor(const py::object& asset, const sm::PoseRequest& pose, const sm::Framing& framing) {
    const Asset& a = asset.cast<const Asset&>();
    if (framing.mode == sm::FrameMode::Pose) return asValueError([&] { return sm::framingBounds(a.asset, pose, framing); });
    if (asset.ptr() != framedAsset_.ptr()) {
      restFraming_.clear();
      framedAsset_ = asset;
    }
    const std::size_t clip = asValueError([&] { return sm::chosenAnimation(a.asset, pose); });
    std::string key = std::to_string(clip) + "|" + framing.lookAt;
    if (framing.point) {
      key += "|" + std::to_string(framing.point->x) + "," + std::to_string(framing.point->y) + "," +
             std::to_string(framing.point->z);
    }
    const auto kept = restFraming_.find(key);
    if (kept != restFraming_.end()) return kept->second;
    return restFraming_[key] = asValueError([&] { return sm::framingBounds(a.asset, pose, framing); });
  }

  // Draws the rows, a submission at a time, with the GIL let go (the asset is kept alive with
  // the renderer's kept scene: the library keeps it by address).
  void draw(const py::object& asset, const std::vector<BatchRow>& rows, BatchOutputs& out) {
    if (rows.empty()) return;
    sm::AssetRenderer& renderer = live();
    if (asset.ptr() != drawnAsset_.ptr()) {
      renderer.forget();
      drawnAsset_ = asset;
    }
    const sm::MorphAsset& a = asset.cast<const Asset&>().asset;
    py::gil_scoped_release release;
    renderer.render(a, rows, out.wantDepth || out.wantMask,
                      [&](std::size_t i, const sm::FrameReadback& frame) { out.write(i, frame); });
  }

  // (yaw, pitch[, distance[, fov]]) in degrees, as --camera; distance 0 frames the asset.
  static sm::Camera cameraOf(const py::object& camera) {
    if (!py::isinstance<py::sequence>(camera) || py::isinstance<py::str>(camera)) {
      throw py::type_error("camera: expected (yaw, pitch[, distance[, fov]]) in degrees, not " + typeName(camera));
    }
    const py::sequence s = camera.cast<py::sequence>();
    if (s.size() < 2 || s.size() > 4) {
      throw py::value_error("camera: expected (yaw, pitch[, distance[, fov]]), not " + std::to_string(s.size()) + " values");
    }
    static const char* const names[] = {"camera yaw", "camera pitch", "camera distance", "camera fov"};
    std::vector<float> values;
    for (std::size_t i = 0; i < s.size(); ++i) values.push_back(float(numberOf(s[i], names[i])));
    if (values.size() > 2 && values[2] < 0.0f) throw py::value_error("camera distance must be 0 (frame) or more");
    if (values.size() > 3 && !(values[3] > 0.0f && values[3] < 180.0f)) {
      throw py::value_error("camera fov must be in (0, 180) degrees, not " + py::repr(s[3]).cast<std::string>());
    }
    sm::Camera c;
    c.yawDegrees = values[0];
    c.pitchDegrees = values[1];
    if (values.size() > 2) c.distance = values[2];
    if (values.size() > 3) c.fovDegrees = values[3];
    return c;
  }

  py::object deviceObject_;  // keeps the device alive as long as the renderer
  Device* device_;
  std::unique_ptr<sm::AssetRenderer> renderer_;
  sm::RenderSettings settings_;  // renderer_'s
  py::object drawnAsset_;        // the asset renderer_ keeps scenes of, kept alive with them
  py::object framedAsset_;                          // the asset restFraming_ holds bounds of
  std::map<std::string, sm::Bounds> restFraming_;  // by animation, look-at and point
};

void Device::close() {
  while (!renderers.empty()) renderers.back()->close();  // their GPU objects go before the device
  context.reset();
}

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

py::dict compare(const py::object& image, const py::object& golden, float threshold, double failFraction) {
  const sm::Image a = fromBytes(image, "compare: image");
  const bool isPath = py::isinstance<py::str>(golden) || py::hasattr(golden, "__fspath__");
  if (isPath) requireFile(golden.cast<std::filesystem::path>());
  const sm::Image b = isPath ? asValueError([&] { return sm::loadImage(golden.cast<std::filesystem::path>()); })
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
      .def_property_readonly("name", &Device::name)
      .def_property_readonly("validation", [](const Device& d) { return d.live().validationEnabled(); },
                             "whether the Khronos validation layer is on (SPARSEMORPH_VALIDATION=1)")
      .def_property_readonly("validation_messages", [](const Device& d) { return d.live().validationMessages(); },
                             "the validation layer's errors and warnings since the last clear")
      .def("clear_validation_messages", [](Device& d) { d.live().clearValidationMessages(); })
      .def("close", &Device::close,
           "releases the device now, and every Renderer made on it; using either afterwards is a RuntimeError")
      .def_property_readonly("closed", [](const Device& d) { return !d.context; })
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](Device& d, const py::args&) { d.close(); })
      .def("__repr__", [](const Device& d) {
        return d.context ? "<sparsemorph.Device '" + d.context->deviceName() + "'>" : std::string("<sparsemorph.Device (closed)>");
      });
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
      .def_property_readonly("vertex_count", &Asset::vertexCount)
      .def("__repr__",
           [](const Asset& a) {
             return "<sparsemorph.Asset '" + a.path + "': " + std::to_string(a.targetNames().size()) + " targets, " +
                    std::to_string(a.asset.meshes.size()) + " meshes, " + std::to_string(a.vertexCount()) + " vertices>";
           })
      .def("pose", &pose, py::arg("weights") = py::none(), py::arg("time") = py::none(),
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
  py::class_<Renderer>(m, "Renderer")
      .def(py::init<py::object, const py::object&, const py::object&, const py::object&, const py::object&,
                    const py::object&>(),
           py::arg("device"), py::arg("width") = 512, py::arg("height") = 512, py::arg("method") = "sparse",
           py::arg("shading") = "lit", py::arg("samples") = 1)
      .def("render", &Renderer::render, py::arg("asset"), py::arg("weights") = py::none(), py::arg("time") = py::none(),
           py::arg("animation") = py::none(), py::arg("camera") = py::none(), py::arg("frame") = "rest",
           py::arg("look_at") = py::none(), py::arg("depth") = false, py::arg("mask") = false,
           "the asset posed and drawn: uint8 (H, W, 4), the bytes morphrender --out writes; with depth "
           "and/or mask a tuple (image, depth, mask) of those asked for: float32 (H, W) distances along "
           "the view axis (0 where nothing was drawn), bool (H, W) where something was. The camera frames the "
           "asset at rest (with a time, its whole animation) so that only the mesh moves; frame='pose' frames "
           "this pose's own bounds; look_at a node or mesh name, or a point (x, y, z)")
      .def("render_batch", &Renderer::renderBatch, py::arg("asset"), py::arg("weights") = py::none(),
           py::arg("cameras") = py::none(),
           py::arg("time") = py::none(), py::arg("animation") = py::none(), py::arg("frame") = "rest",
           py::arg("look_at") = py::none(), py::arg("depth") = false, py::arg("mask") = false,
           "a (B, K) array of weights (or a list of what render takes) drawn as B images, uint8 (B, H, W, 4), "
           "each equal to render's: the poses of a submission evaluated once together, batch_frames "
           "images to a submission; cameras and time one for all or one per row (without weights, a row per "
           "time or camera); depth and mask as render")
      .def("camera_matrices", &Renderer::cameraMatrices, py::arg("asset"), py::arg("weights") = py::none(),
           py::arg("time") = py::none(), py::arg("animation") = py::none(), py::arg("camera") = py::none(),
           py::arg("frame") = "rest", py::arg("look_at") = py::none(),
           "(view, projection), float32 (4, 4) each, for column vectors: the camera render() frames this pose "
           "with; projection to Vulkan clip space (y down, depth 0 to 1)")
      .def_property_readonly("width", &Renderer::width)
      .def_property_readonly("height", &Renderer::height)
      .def_property_readonly("method", &Renderer::method)
      .def_property_readonly("batch_frames", &Renderer::batchFrames,
                             "the most images one submission of render_batch draws (and evaluates together)")
      .def("close", &Renderer::close, "releases its GPU objects now; using it afterwards is a RuntimeError")
      .def_property_readonly("closed", &Renderer::closed)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](Renderer& r, const py::args&) { r.close(); })
      .def("__repr__", &Renderer::repr);
  m.attr("__version__") = SPARSEMORPH_VERSION;
  {  // every name Renderer's method takes, auto last: the registry's, so the tools check before any work
    py::list methods;
    const std::string names = sm::morphMethodNames(",", true);
    for (std::size_t start = 0; start <= names.size();) {
      const std::size_t end = std::min(names.find(',', start), names.size());
      methods.append(names.substr(start, end - start));
      start = end + 1;
    }
    m.attr("METHODS") = py::tuple(methods);
  }
  const sm::Camera defaults;
  m.attr("DEFAULT_CAMERA") = py::make_tuple(defaults.yawDegrees, defaults.pitchDegrees, defaults.distance, defaults.fovDegrees);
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
