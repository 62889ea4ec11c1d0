#pragma once
// sparsemorph.Device: a Context, and the Renderers made on it (closed with it).
#include <memory>
#include <vector>

#include "binding/common.h"

namespace sparsemorph_python {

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

void bindDevice(py::module_& m);

}  // namespace sparsemorph_python
