#include "binding/renderer.h"

namespace sparsemorph_python {

void Device::close() {
  while (!renderers.empty()) renderers.back()->close();  // their GPU objects go before the device
  context.reset();
}

void bindDevice(py::module_& m) {
  py::class_<Device>(m, "Device",
                     "A Vulkan device: lavapipe by default (the goldens' pixels), or a GPU by name substring or "
                     "index, as the tools' --device. close() or a with block releases it and its Renderers.")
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
}

namespace {

std::string shapeOf(const py::object& a) {
  if (a.is_none()) return "None";
  const py::array array = a.cast<py::array>();
  std::string out = "(";
  for (py::ssize_t i = 0; i < array.ndim(); ++i) out += (i ? ", " : "") + std::to_string(array.shape(i));
  return out + (array.ndim() == 1 ? ",)" : ")") + " " + py::str(array.dtype()).cast<std::string>();
}

}  // namespace

void bindRenderer(py::module_& m) {
  py::class_<Rendered>(m, "Rendered",
                       "What Renderer.render and render_batch return. image: uint8 (H, W, 4), sRGB RGBA, row 0 "
                       "at the top, the bytes morphrender --out writes. depth: float32 (H, W), the distance of the "
                       "nearest surface along the view axis in the asset's units, 0 where nothing was drawn; mask: "
                       "bool (H, W), where something was drawn; each None unless asked for. A batch's have a "
                       "leading B.")
      .def_readonly("image", &Rendered::image)
      .def_readonly("depth", &Rendered::depth)
      .def_readonly("mask", &Rendered::mask)
      .def("__repr__", [](const Rendered& r) {
        return "<sparsemorph.Rendered image " + shapeOf(r.image) + ", depth " + shapeOf(r.depth) + ", mask " +
               shapeOf(r.mask) + ">";
      });
  py::class_<Renderer>(m, "Renderer",
                       "Draws assets offscreen on a Device. width and height in pixels; method one of METHODS "
                       "(or 'name:key=value,...'); shading 'lit', 'normals' or 'heat'; samples the MSAA count "
                       "(1, 2, 4 or 8). Keeps one target and the last asset's scenes; close() or a with block "
                       "releases them.")
      .def(py::init<py::object, const py::object&, const py::object&, const py::object&, const py::object&,
                    const py::object&>(),
           py::arg("device"), py::arg("width") = 512, py::arg("height") = 512, py::kw_only(),
           py::arg("method") = "default", py::arg("shading") = "lit", py::arg("samples") = 1)
      .def("render", &Renderer::render, py::arg("asset"), py::arg("weights") = py::none(), py::kw_only(),
           py::arg("time") = py::none(), py::arg("animation") = py::none(), py::arg("camera") = py::none(),
           py::arg("frame") = "rest", py::arg("look_at") = py::none(), py::arg("depth") = false,
           py::arg("mask") = false,
           "The asset posed and drawn: a Rendered (.image uint8 (H, W, 4); .depth, .mask where asked for). "
           "weights: None (the asset's defaults), a dict of target or expression name -> weight, or a 1-D "
           "array in Asset.target_names order. time: seconds into animation (a name or an index; None: the "
           "first). camera: (yaw, pitch[, distance[, fov]]) in degrees, as morphrender --camera; distance 0 "
           "frames the asset. frame='rest' frames the asset at rest (with a time, its whole animation) so "
           "that only the mesh moves; 'pose' this pose's own bounds. look_at: a node or mesh name, or a point "
           "(x, y, z).")
      .def("render_batch", &Renderer::renderBatch, py::arg("asset"), py::arg("weights") = py::none(), py::kw_only(),
           py::arg("cameras") = py::none(), py::arg("time") = py::none(), py::arg("animation") = py::none(),
           py::arg("frame") = "rest", py::arg("look_at") = py::none(), py::arg("depth") = false,
           py::arg("mask") = false,
           "B images in one call: a Rendered of (B, H, W, ...) arrays, each image equal to render's for its "
           "row. weights: a (B, K) array in target_names order, a list of what render takes, or one pose "
           "(a dict or a 1-D array) for every row. cameras and time: one for every row or one per row "
           "(without weights, a row per time or per camera: an animation, a turntable). The poses of a "
           "submission (up to batch_frames) are evaluated together and drawn in one submission.")
      .def("camera_matrices", &Renderer::cameraMatrices, py::arg("asset"), py::arg("weights") = py::none(),
           py::kw_only(), py::arg("time") = py::none(), py::arg("animation") = py::none(),
           py::arg("camera") = py::none(), py::arg("frame") = "rest", py::arg("look_at") = py::none(),
           "(view, projection), float32 (4, 4) each, for column vectors: the camera render() frames this pose "
           "with (arguments as render's); projection to Vulkan clip space (y down, depth 0 to 1)")
      .def_property_readonly("width", &Renderer::width)
      .def_property_readonly("height", &Renderer::height)
      .def_property_readonly("method", &Renderer::method, "the method it was made with (a name from METHODS, or a spec)")
      .def_property_readonly("batch_frames", &Renderer::batchFrames,
                             "the most images one submission of render_batch draws (and evaluates together)")
      .def("close", &Renderer::close, "releases its GPU objects now; using it afterwards is a RuntimeError")
      .def_property_readonly("closed", &Renderer::closed)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](Renderer& r, const py::args&) { r.close(); })
      .def("__repr__", &Renderer::repr);
}

}  // namespace sparsemorph_python
