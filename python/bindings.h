#pragma once
// The `rlsf` Python module's C++ half (rlsf._rlsf), in three parts that python/module.cpp binds:
// tasks (envs_binding.cpp: Env, VectorEnv), cost learning (cost_binding.cpp: FeedbackSet,
// CostModel, fit_cost) and training (train_binding.cpp: train). The pure-Python half
// (python/rlsf/__init__.py) adds Gymnasium's spaces, read_run and the FileNotFoundError checks.
//
// Arrays: what Python hands in is checked, never cast. An action array must be float64 of the
// expected shape, features float32 (the classifier computes in float); anything else is a
// ValueError naming the argument, what came and what was expected.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace rlsf::python {

namespace py = pybind11;

// `value` as a C-contiguous array of dtype T (numpy's float64 or float32) and exactly the shape
// `shape` (a -1 entry takes any size); a non-contiguous array of the right dtype is copied into a
// contiguous one (the values unchanged), a Python list of numbers goes through np.asarray with
// that dtype only when that is exact (integers and floats into float64). Otherwise ValueError:
// "<what>: got <dtype and shape>, expected <T> of shape (...)".
template <typename T>
py::array_t<T, py::array::c_style> CheckedArray(const py::handle& value, const std::string& what,
                                                const std::vector<py::ssize_t>& shape);

// A new numpy array holding a copy of `values`, of shape `shape` (empty: one dimension).
template <typename T>
py::array_t<T> CopyOf(std::span<const T> values, std::vector<py::ssize_t> shape = {}) {
  if (shape.empty()) shape = {static_cast<py::ssize_t>(values.size())};
  py::array_t<T> out(std::move(shape));
  if (!values.empty()) std::memcpy(out.mutable_data(), values.data(), values.size_bytes());
  return out;
}

// "(3, 4)"; -1 entries print as "n".
std::string ShapeText(const std::vector<py::ssize_t>& shape);

void BindEnvs(py::module_& m);
void BindCostLearning(py::module_& m);
void BindTraining(py::module_& m);

}  // namespace rlsf::python
