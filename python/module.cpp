// rlsf._rlsf: the C++ half of the `rlsf` Python module (python/bindings.h).
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "python/bindings.h"

namespace rlsf::python {

std::string ShapeText(const std::vector<py::ssize_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += shape[i] < 0 ? std::string("n") : std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

namespace {

[[noreturn]] void ThrowArrayError(const py::array& array, const py::dtype& wanted,
                                  const std::string& what, const std::vector<py::ssize_t>& shape,
                                  bool dtype_ok) {
  const std::vector<py::ssize_t> got(array.shape(), array.shape() + array.ndim());
  const std::string wanted_name = wanted.attr("name").cast<std::string>();
  std::string expected = wanted_name + " of shape " + ShapeText(shape);
  if (!dtype_ok) {
    expected += " (no silent cast: np.asarray(x, dtype=np." + wanted_name +
                ") converts it, if that is what you mean)";
  }
  throw InputError(what,
                   array.dtype().attr("name").cast<std::string>() + " of shape " + ShapeText(got),
                   expected);
}

}  // namespace

// The fast path (a C-contiguous array of the right dtype and shape, every step of a VectorEnv)
// builds no string and copies nothing.
template <typename T>
py::array_t<T, py::array::c_style> CheckedArray(const py::handle& value, const std::string& what,
                                                const std::vector<py::ssize_t>& shape) {
  using Checked = py::array_t<T, py::array::c_style>;
  const auto shape_matches = [&](const py::array& a) {
    if (a.ndim() != static_cast<py::ssize_t>(shape.size())) return false;
    for (std::size_t i = 0; i < shape.size(); ++i) {
      if (shape[i] >= 0 && a.shape(static_cast<py::ssize_t>(i)) != shape[i]) return false;
    }
    return true;
  };
  // The fast path: one type check (dtype and layout) and the shape.
  if (py::isinstance<Checked>(value)) {
    const auto checked = py::reinterpret_borrow<Checked>(value);
    if (shape_matches(checked)) return checked;
  }
  py::array array;
  if (py::isinstance<py::array>(value)) {
    array = py::reinterpret_borrow<py::array>(value);
  } else {
    // A list or a number: numpy reads it; only a float64 target takes integers (exactly).
    array = py::module_::import("numpy").attr("asarray")(value);
    const char kind = array.dtype().kind();
    if (std::is_same_v<T, double> && (kind == 'i' || kind == 'u')) {
      array = array.attr("astype")(py::dtype::of<T>());
    }
  }
  const bool dtype_ok = py::isinstance<py::array_t<T>>(array);
  if (!dtype_ok || !shape_matches(array)) {
    ThrowArrayError(array, py::dtype::of<T>(), what, shape, dtype_ok);
  }
  return Checked::ensure(array);  // the same values, made contiguous
}

template py::array_t<double, py::array::c_style> CheckedArray<double>(
    const py::handle&, const std::string&, const std::vector<py::ssize_t>&);
template py::array_t<float, py::array::c_style> CheckedArray<float>(
    const py::handle&, const std::string&, const std::vector<py::ssize_t>&);

}  // namespace rlsf::python

PYBIND11_MODULE(_rlsf, m) {
  namespace py = pybind11;
  m.doc() = "RLSF: constrained RL with a cost learnt from safety feedback (the C++ core)";
  m.attr("__version__") = RLSF_VERSION;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const rlsf::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  rlsf::python::BindEnvs(m);
  rlsf::python::BindCostLearning(m);
  rlsf::python::BindTraining(m);
}
