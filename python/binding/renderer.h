#pragma once
// sparsemorph.Renderer: an AssetRenderer (sparsemorph/scene/asset_renderer.h) with its rows
// resolved from Python's weights, times, cameras and framing, and its frames written into numpy
// arrays.
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "binding/asset.h"
#include "binding/device.h"

namespace sparsemorph_python {

// A batch's images (uint8 (B, H, W, 4)) and, when asked for, depth (float32 (B, H, W)) and mask
// (bool (B, H, W)), written while the GIL is let go: the arrays are made before.
// What render and render_batch return, whatever was asked: the image, and the depth and mask
// where asked for (None otherwise); a batch's with a leading B.
struct Rendered {
  py::object image, depth, mask;
};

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
  // One image (H, W, ...) or a batch (B, H, W, ...).
  Rendered result(bool single) const {
    const auto one = [&](const py::object& a) { return single ? py::object(a[py::int_(0)]) : a; };
    return {one(color), wantDepth ? one(depth) : py::none(), wantMask ? one(mask) : py::none()};
  }
};

// One row of a batch, resolved before any GPU work: its weights, node worlds, camera and the
// bounds that camera frames.
using BatchRow = sm::AssetFrame;

// frame ("rest" or "pose") and look_at (None, a node or mesh name, or a point (x, y, z)).
inline sm::Framing framingOf(const py::object& frame, const py::object& lookAt) {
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
    // Types here; the values are the library's to check (as for the tools): ValueError with its message.
    constexpr std::int64_t kAny = std::numeric_limits<std::uint32_t>::max();
    sm::AssetRendererOptions options;
    options.render.width = std::uint32_t(integerOf(widthObject, "Renderer: width", 0, kAny));
    options.render.height = std::uint32_t(integerOf(heightObject, "Renderer: height", 0, kAny));
    options.render.samples = std::uint32_t(integerOf(samplesObject, "Renderer: samples", 0, kAny));
    options.render.batchFrames = 0;  // sized by the read-back memory
    options.scene.method = stringOf(methodObject, "Renderer: method");
    const std::string shading = stringOf(shadingObject, "Renderer: shading");
    renderer_ = asValueError([&] {
      options.render.shading = sm::shadingNamed(shading);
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

  Rendered render(const py::object& asset, const py::object& weights, const py::object& time,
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
  Rendered renderBatch(const py::object& asset, const py::object& weights, const py::object& cameras,
                         const py::object& time, const py::object& animation, const py::object& frame,
                         const py::object& lookAt, bool depth, bool mask) {
    const Asset& a = assetOf(asset);
    live();
    const InUse inUse(device_->busy);
    const sm::Framing framing = framingOf(frame, lookAt);
    const bool oneCamera = cameras.is_none() || isCamera(cameras);
    const bool oneTime = time.is_none() || !py::isinstance<py::sequence>(time);
    // Without weights, a row per time (or per camera): an animation, or a turntable, at its defaults.
    // Without weights, or with one pose (a dict, a 1-D array): a row per time (or per camera),
    // that pose in each: an animation, or a turntable.
    const std::size_t broadcast = !oneTime ? py::len(time) : !oneCamera ? py::len(cameras) : 1;
    const std::vector<py::object> poses =
        weights.is_none() || isOnePose(weights) ? std::vector<py::object>(broadcast, weights) : batchPoses(a, weights);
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
  static bool isOnePose(const py::object& weights) {
    if (py::isinstance<py::dict>(weights)) return true;
    return py::isinstance<py::array>(weights) && weights.cast<py::array>().ndim() == 1;
  }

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
    sm::Camera c;
    c.yawDegrees = values[0];
    c.pitchDegrees = values[1];
    if (values.size() > 2) c.distance = values[2];
    if (values.size() > 3) c.fovDegrees = values[3];
    asValueError([&] { sm::checkCamera(c); });  // the library's rule, as --camera's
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

void bindRenderer(py::module_& m);

}  // namespace sparsemorph_python
