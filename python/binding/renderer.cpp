#include "binding/renderer.h"

namespace sparsemorph_python {

void Device::close() {
  while (!renderers.empty()) renderers.back()->close();  // their GPU objects go before the device
  context.reset();
}

void bindDevice(py::module_& m) {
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
}

void bindRenderer(py::module_& m) {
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
}

}  // namespace sparsemorph_python
