#pragma once
// What every file of the binding shares: argument conversion with the errors Python users expect
// (TypeError for a wrong type, ValueError for a bad value, FileNotFoundError for a missing file),
// and the one-thread-at-a-time rule of a device.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <sparsemorph/sparsemorph.h>

namespace sparsemorph_python {

namespace py = pybind11;
namespace sm = sparsemorph;

// Input errors (loading, naming, shapes) as ValueError; the rest of the library's as RuntimeError.
template <typename F>
inline auto asValueError(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const sm::Error& e) {
    throw py::value_error(e.what());
  }
}

// A file the call reads: FileNotFoundError (errno ENOENT, the path as filename) where there is
// none, as Python's own open() says it; what is in a file that is there is the library's to check.
inline void requireFile(const std::filesystem::path& path) {
  std::error_code ignored;
  if (std::filesystem::exists(path, ignored)) return;
  const py::object error = py::module_::import("builtins").attr("FileNotFoundError")(
      ENOENT, path.string() + ": cannot open the file (no such file)", path.string());
  PyErr_SetObject(PyExc_FileNotFoundError, error.ptr());
  throw py::error_already_set();
}

inline std::string typeName(const py::handle& v) { return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(); }

// A Python number (int, float, a numpy scalar; not bool, str or None) as a double: TypeError
// naming `what` for anything else, ValueError for a value that is not finite.
inline double numberOf(const py::handle& v, const std::string& what) {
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
inline float weightOf(const py::handle& v, const std::string& what) {
  const double d = numberOf(v, what);
  if (std::fabs(d) > double(sm::MeshLimits::maxAbsWeight)) {
    throw py::value_error(what + " is " + py::repr(v).cast<std::string>() + ", past the bound of |w| <= 1e6");
  }
  return float(d);
}

// An int (a numpy integer too; not bool) in [lo, hi]: TypeError or ValueError naming `what`.
inline std::int64_t integerOf(const py::handle& v, const std::string& what, std::int64_t lo, std::int64_t hi) {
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

inline std::string stringOf(const py::handle& v, const std::string& what) {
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

}  // namespace sparsemorph_python
