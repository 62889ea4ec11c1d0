// The Python module's native part (`sparsemorph._sparsemorph`), over the public C++ API, one file
// per object: marshalling only, the work is the library's. No global state: every object holds
// what it uses. The GIL is released while the GPU works. Bad input raises ValueError with the
// library's message (naming the file, target or field), a file that is not there
// FileNotFoundError, a device failure RuntimeError.
#include <string>
#include <vector>

#include "binding/asset.h"
#include "binding/device.h"
#include "binding/renderer.h"

namespace sparsemorph_python {
namespace {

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

sm::CompareResult compare(const py::object& image, const py::object& golden, float threshold, double failFraction,
                          float warnThreshold, double warnFraction) {
  const sm::Image a = fromBytes(image, "compare: image");
  const bool isPath = py::isinstance<py::str>(golden) || py::hasattr(golden, "__fspath__");
  if (isPath) requireFile(golden.cast<std::filesystem::path>());
  const sm::Image b = isPath ? asValueError([&] { return sm::loadImage(golden.cast<std::filesystem::path>()); })
                             : fromBytes(golden, "compare: golden");
  return asValueError([&] { return sm::compareImages(a, b, {threshold, failFraction, warnThreshold, warnFraction}); });
}

// morphrender --report's difference image (the library's diffImage: |actual - golden| per channel
// on the 8-bit scale, the threshold mid-grey, alpha opaque) as uint8 (H, W, 4).
py::array_t<std::uint8_t> difference(const py::object& image, const py::object& golden, float threshold) {
  const sm::Image a = fromBytes(image, "difference: image"), b = fromBytes(golden, "difference: golden");
  sm::CompareSettings settings;
  settings.threshold = threshold;
  asValueError([&] { sm::checkCompareSettings(settings); });
  const sm::Image d = sm::diffImage(a, b, settings);
  py::array_t<std::uint8_t> out({py::ssize_t(d.height), py::ssize_t(d.width), py::ssize_t(4)});
  std::uint8_t* bytes = out.mutable_data();
  for (std::size_t i = 0; i < d.rgba.size(); ++i) {
    const float encoded = i % 4 == 3 ? d.rgba[i] : sm::encodeSrgb(d.rgba[i]);
    bytes[i] = static_cast<std::uint8_t>(std::lround(std::clamp(encoded, 0.0f, 1.0f) * 255.0f));
  }
  return out;
}

py::dict asDict(const sm::CompareResult& r) {
  py::dict out;
  out["passed"] = r.pass;
  out["mean_error"] = r.meanError;
  out["max_error"] = r.maxError;
  out["failing_pixels"] = r.failingPixels;
  out["warning"] = r.warning;
  out["warning_pixels"] = r.warningPixels;
  out["pixels"] = r.pixels;
  out["summary"] = r.summary;
  return out;
}

// rows: dicts with the report's keys (regress.py's entries, mapped there); paths as str.
void writeReport(const std::string& title, const py::list& rows, const std::filesystem::path& file) {
  std::vector<sm::CompareReportRow> out;
  for (const py::handle item : rows) {
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    sm::CompareReportRow r;
    const auto text = [&](const char* key) { return d.contains(key) ? py::str(d[key]).cast<std::string>() : std::string(); };
    r.name = text("name");
    r.asset = text("asset");
    r.pose = text("pose");
    r.method = text("method");
    r.outcome = text("outcome");
    r.summary = text("summary");
    if (d.contains("mean_error")) r.meanError = d["mean_error"].cast<double>();
    if (d.contains("max_error")) r.maxError = d["max_error"].cast<double>();
    if (d.contains("failing_pixels")) r.failingPixels = d["failing_pixels"].cast<std::uint64_t>();
    if (d.contains("pixels")) r.pixels = d["pixels"].cast<std::uint64_t>();
    if (d.contains("threshold")) r.threshold = d["threshold"].cast<float>();
    r.actual = text("actual");
    r.expected = text("expected");
    r.diff = text("diff");
    r.thumbnail = text("thumbnail");
    out.push_back(std::move(r));
  }
  asValueError([&] { sm::writeCompareReport(title, out, file); });
}

void bindComparison(py::module_& m) {
  py::class_<sm::CompareResult>(m, "Comparison",
                                "compare()'s verdict, truthy when the image passed: morphrender --compare's rule "
                                "(a pixel fails where a channel differs by more than threshold, in 0..1 of the "
                                "8-bit range; the image fails past fail_fraction of failing pixels).")
      .def_property_readonly("passed", [](const sm::CompareResult& r) { return r.pass; })
      .def_readonly("mean_error", &sm::CompareResult::meanError, "mean absolute channel difference, 0..1")
      .def_readonly("max_error", &sm::CompareResult::maxError, "largest channel difference, 0..1")
      .def_readonly("failing_pixels", &sm::CompareResult::failingPixels)
      .def_readonly("warning", &sm::CompareResult::warning, "passed, with more than warn_fraction past warn_threshold")
      .def_readonly("warning_pixels", &sm::CompareResult::warningPixels)
      .def_readonly("pixels", &sm::CompareResult::pixels)
      .def_readonly("summary", &sm::CompareResult::summary, "one line, as morphrender prints it")
      .def("as_dict", &asDict, "the fields as a dict (for JSON reports)")
      .def("__bool__", [](const sm::CompareResult& r) { return r.pass; })
      .def("__repr__", [](const sm::CompareResult& r) {
        return std::string("<sparsemorph.Comparison ") + (!r.pass ? "FAILED" : r.warning ? "passed with a warning" : "passed") +
               ": " + r.summary + ">";
      });
}

}  // namespace
}  // namespace sparsemorph_python

PYBIND11_MODULE(_sparsemorph, m) {
  using namespace sparsemorph_python;
  m.doc() = "Blend shapes evaluated on the GPU from sparse deltas (the native part of sparsemorph)";
  bindDevice(m);
  bindAsset(m);
  bindRenderer(m);
  bindComparison(m);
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
  m.def("compare", &compare, py::arg("image"), py::arg("golden"), py::kw_only(), py::arg("threshold") = 2.5f / 255.0f,
        py::arg("fail_fraction") = 0.002, py::arg("warn_threshold") = 0.0f, py::arg("warn_fraction") = 0.0,
        "image (uint8 (H, W, 4), as Rendered.image) against golden (a PNG path or such an array), by "
        "morphrender --compare's rule: a Comparison, truthy when it passed (a warning too: see .warning; "
        "warn_threshold 0 gives none)");
  m.def("difference", &difference, py::arg("image"), py::arg("golden"), py::kw_only(),
        py::arg("threshold") = 2.5f / 255.0f,
        "morphrender --report's difference image of two uint8 (H, W, 4) arrays: per channel |image - golden| "
        "on the 8-bit scale with the threshold at mid-grey, alpha opaque; uint8 (H, W, 4)");
  m.def("write_compare_report", &writeReport, py::arg("title"), py::arg("rows"), py::arg("file"),
        "the regression report page (sparsemorph/tools/compare_report.h): rows of dicts with name, asset, "
        "pose, method, outcome (passed, warning, failed, missing, accepted, error), summary, the figures and "
        "the PNG paths actual, expected, diff, thumbnail");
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
