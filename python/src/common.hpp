// SPDX-License-Identifier: MIT
// Shared helpers of the Python bindings: numpy <-> Vec3 arrays, argument checks.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <string>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::python {

namespace py = pybind11;

/// A C-contiguous float64 view of any array-like (lists, ints are converted).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Points given as (3,) or (n, 3).
struct Points {
  const double* data = nullptr;
  std::size_t n = 0;
  bool single = false;  ///< the input was one (3,) point
  Vec3 at(std::size_t i) const { return Vec3(data[3 * i], data[3 * i + 1], data[3 * i + 2]); }
};

/// Throws perimeter::InputError naming `what` unless `a` has shape (3,) or (n, 3).
inline Points as_points(const DoubleArray& a, const char* what) {
  Points p;
  p.data = a.data();
  if (a.ndim() == 1 && a.shape(0) == 3) {
    p.n = 1;
    p.single = true;
  } else if (a.ndim() == 2 && a.shape(1) == 3) {
    p.n = static_cast<std::size_t>(a.shape(0));
  } else {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw InputError(std::string(what) + ": expected an array of shape (3,) or (n, 3), got shape " + shape);
  }
  return p;
}

/// (n, 3) points only (an empty (0, 3) array is fine).
inline Points as_point_list(const DoubleArray& a, const char* what) {
  if (a.ndim() == 1 && a.shape(0) == 0) return Points{a.data(), 0, false};
  Points p = as_points(a, what);
  if (p.single && a.ndim() == 1) {
    throw InputError(std::string(what) + ": expected an array of shape (m, 3), got shape (3,)");
  }
  return p;
}

inline void require_finite(const Points& p, const char* what) {
  for (std::size_t i = 0; i < 3 * p.n; ++i) {
    if (!std::isfinite(p.data[i])) {
      throw InputError(std::string(what) + ": row " + std::to_string(i / 3) + ": expected finite coordinates");
    }
  }
}

inline Vec3 as_vec3(const DoubleArray& a, const char* what) {
  const Points p = as_points(a, what);
  if (!p.single) throw InputError(std::string(what) + ": expected an array of shape (3,)");
  return p.at(0);
}

/// A new float64 array of the given shape.
inline py::array_t<double> new_array(std::vector<py::ssize_t> shape) { return py::array_t<double>(shape); }

/// (n,) or scalar depending on the input's shape.
inline py::object scalars_out(std::vector<double>&& v, bool single) {
  if (single) return py::float_(v[0]);
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// (n, 3) or (3,) depending on the input's shape.
inline py::array_t<double> vectors_out(const std::vector<Vec3>& v, bool single) {
  py::array_t<double> a = single ? new_array({3}) : new_array({static_cast<py::ssize_t>(v.size()), 3});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    d[3 * i] = v[i].x();
    d[3 * i + 1] = v[i].y();
    d[3 * i + 2] = v[i].z();
  }
  return a;
}

void bind_curve(py::module_& m);
void bind_control(py::module_& m);
void bind_sim(py::module_& m);
void bind_run_folder(py::module_& m);
void bind_dynamics(py::module_& m);

}  // namespace perimeter::python
