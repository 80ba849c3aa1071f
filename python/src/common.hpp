// SPDX-License-Identifier: MIT
// Shared helpers of the Python bindings: numpy <-> Vec3 arrays, argument checks.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::python {

namespace py = pybind11;

/// A C-contiguous float64 view of any array-like (lists, ints are converted).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An argument taken as any Python object and converted in the function's
/// body, so that a wrong shape or type is an error naming the argument and
/// the expected shape (as_array, as_vec3, ...), not pybind11's generic
/// "incompatible function arguments". Shown as numpy.typing.ArrayLike.
struct ArrayLike {
  py::object obj;
};

/// A scalar argument taken as any Python object and converted in the
/// function's body by as_real / as_integer, so that a str, None or list is a
/// TypeError naming the argument ("dt: expected a number, got str"), not
/// pybind11's generic "incompatible function arguments". Shown as float / int.
struct Real {
  py::object obj;
};
struct Integer {
  py::object obj;
};

inline std::string type_name(const py::handle& o) {
  return std::string(py::str(py::type::handle_of(o).attr("__name__")));
}

/// numpy.number, numpy.integer and numpy.ndarray (numpy is imported once).
inline const py::object& numpy_type(const char* name) {
  static py::object number = py::module_::import("numpy").attr("number");
  static py::object integer = py::module_::import("numpy").attr("integer");
  static py::object ndarray = py::module_::import("numpy").attr("ndarray");
  const std::string n = name;
  return n == "number" ? number : n == "integer" ? integer : ndarray;
}

/// A Python int or float, a numpy number or a 0-d numeric array as a
/// double; bool, str, None, lists etc. are a TypeError naming `what`. With
/// `finite`, NaN and infinities are an InputError (a ValueError) naming it.
inline double as_real(const py::handle& o, const std::string& what, bool finite = false) {
  bool ok = !PyBool_Check(o.ptr()) && (PyFloat_Check(o.ptr()) || PyLong_Check(o.ptr()) ||
                                       py::isinstance(o, numpy_type("number")));
  if (!ok && py::isinstance(o, numpy_type("ndarray"))) {
    const py::array a = py::reinterpret_borrow<py::array>(o);
    const char kind = a.dtype().kind();
    ok = a.ndim() == 0 && (kind == 'f' || kind == 'i' || kind == 'u');
  }
  if (!ok) throw py::type_error(what + ": expected a number, got " + type_name(o));
  const double v = py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(o)));
  if (finite && !std::isfinite(v)) {
    throw InputError(what + ": expected a finite number, got " + std::string(py::str(py::float_(v))));
  }
  return v;
}
inline double as_real(const Real& r, const std::string& what, bool finite = false) { return as_real(r.obj, what, finite); }

/// A Python int or a numpy integer (not bool, not a float: numpy's rule for
/// indices); anything else is a TypeError naming `what`.
inline long long as_integer(const py::handle& o, const std::string& what) {
  const bool ok = !PyBool_Check(o.ptr()) && (PyLong_Check(o.ptr()) || py::isinstance(o, numpy_type("integer")));
  if (!ok) throw py::type_error(what + ": expected an integer, got " + type_name(o));
  const py::int_ i(py::reinterpret_borrow<py::object>(o));
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0) throw InputError(what + ": " + std::string(py::str(static_cast<const py::handle&>(i))) + " is out of range");
  return v;
}
inline long long as_integer(const Integer& r, const std::string& what) { return as_integer(r.obj, what); }

/// A str argument; anything else is a TypeError naming `what`.
inline std::string as_text(const py::handle& o, const std::string& what) {
  if (!py::isinstance<py::str>(o)) throw py::type_error(what + ": expected a str, got " + type_name(o));
  return py::cast<std::string>(o);
}

/// Default values of Real / Integer arguments.
inline Real real(double v) { return Real{py::float_(v)}; }
inline Integer integer(long long v) { return Integer{py::int_(v)}; }

/// A read-write double attribute whose setter converts with as_real
/// (TypeError / ValueError naming "Class.name"; finite unless `finite` is false).
template <class C>
void def_real(py::class_<C>& cls, const char* name, double C::*member, const char* doc, bool finite = true) {
  const std::string what = std::string(py::str(cls.attr("__name__"))) + "." + name;
  cls.def_property(
      name, [member](const C& c) { return c.*member; },
      [member, what, finite](C& c, const Real& v) { c.*member = as_real(v, what, finite); }, doc);
}

/// "(2,)", "(4, 3)": numpy's spelling of a shape.
inline std::string shape_text(const py::array& a) {
  std::string shape = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
  shape += a.ndim() == 1 ? ",)" : ")";
  return shape;
}

/// The one wording of a shape error: "WHAT: expected an array of shape
/// EXPECTED, got shape (..)" (InputError, a ValueError).
[[noreturn]] inline void shape_error(const std::string& what, const std::string& expected, const py::array& got) {
  throw InputError(what + ": expected an array of shape " + expected + ", got shape " + shape_text(got));
}

/// `o` as a float64 array; TypeError naming `what` and the expected shape
/// when it is not numbers (None, a str, an object numpy cannot convert).
inline DoubleArray as_array(const py::handle& o, const std::string& what, const std::string& expected) {
  auto type_error = [&] {
    return py::type_error(what + ": expected an array of shape " + expected + " of numbers, got " +
                          std::string(py::str(py::type::handle_of(o).attr("__name__"))));
  };
  if (o.is_none() || py::isinstance<py::str>(o) || py::isinstance<py::bytes>(o)) throw type_error();
  DoubleArray a = DoubleArray::ensure(o);
  if (!a) throw type_error();
  return a;
}

/// "[1, nan, 0]": values for messages.
inline std::string values_text(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) {
    s += (i ? ", " : "") + std::string(py::str(py::float_(v[i])));
  }
  return s + "]";
}

/// InputError "WHAT: expected finite values, got [...]" unless every value is finite.
inline void require_finite_values(const double* v, std::size_t n, const std::string& what) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) throw InputError(what + ": expected finite values, got " + values_text(v, n));
  }
}

/// Points given as (3,) or (n, 3).
struct Points {
  const double* data = nullptr;
  std::size_t n = 0;
  bool single = false;  ///< the input was one (3,) point
  DoubleArray keep{};   ///< the converted array `data` points into (when converted here)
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
    shape_error(what, "(3,) or (n, 3)", a);
  }
  return p;
}

inline Points as_points(const ArrayLike& o, const char* what) {
  DoubleArray a = as_array(o.obj, what, "(3,) or (n, 3)");
  Points p = as_points(a, what);
  p.keep = std::move(a);
  return p;
}

/// (n, 3) points only (an empty (0,) or (0, 3) array is fine).
inline Points as_point_list(const DoubleArray& a, const char* what) {
  if (a.ndim() == 1 && a.shape(0) == 0) return Points{a.data(), 0, false};
  if (a.ndim() != 2 || a.shape(1) != 3) shape_error(what, "(n, 3)", a);
  return Points{a.data(), static_cast<std::size_t>(a.shape(0)), false};
}

inline Points as_point_list(const ArrayLike& o, const char* what) {
  DoubleArray a = as_array(o.obj, what, "(n, 3)");
  Points p = as_point_list(a, what);
  p.keep = std::move(a);
  return p;
}

inline void require_finite(const Points& p, const char* what) {
  for (std::size_t i = 0; i < 3 * p.n; ++i) {
    if (!std::isfinite(p.data[i])) {
      throw InputError(std::string(what) + ": row " + std::to_string(i / 3) + ": expected finite values, got " +
                       values_text(p.data + 3 * (i / 3), 3));
    }
  }
}

/// A fixed-size vector or matrix argument (Eigen, row-major from numpy's
/// C order) of shape (R,) or (R, C), finite unless `finite` is false.
template <class M>
M as_fixed(const ArrayLike& o, const std::string& what, bool finite = true) {
  constexpr int R = M::RowsAtCompileTime, C = M::ColsAtCompileTime;
  const std::string expected =
      C == 1 ? "(" + std::to_string(R) + ",)" : "(" + std::to_string(R) + ", " + std::to_string(C) + ")";
  const DoubleArray a = as_array(o.obj, what, expected);
  const bool ok = C == 1 ? (a.ndim() == 1 && a.shape(0) == R) : (a.ndim() == 2 && a.shape(0) == R && a.shape(1) == C);
  if (!ok) shape_error(what, expected, a);
  if (finite) require_finite_values(a.data(), static_cast<std::size_t>(R * C), what);
  M m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = a.data()[i * C + j];
  return m;
}

inline Vec3 as_vec3(const ArrayLike& o, const std::string& what, bool finite = true) { return as_fixed<Vec3>(o, what, finite); }

/// (3,) only (from an already converted array).
inline Vec3 as_vec3(const DoubleArray& a, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != 3) shape_error(what, "(3,)", a);
  return Vec3(a.data()[0], a.data()[1], a.data()[2]);
}

/// A read-write attribute for a fixed-size Eigen member: reading gives a
/// writable numpy VIEW of the member (obj.position[2] = 1 changes obj; the
/// view keeps obj alive), assigning converts with as_fixed (shape checked,
/// finite unless `finite` is false) naming the attribute.
template <class C, class M>
void def_view(py::class_<C>& cls, const char* name, M C::*member, const std::string& doc, bool finite = true) {
  const std::string what = name;
  cls.def_property(
      name, py::cpp_function([member](C& c) -> M& { return c.*member; }, py::return_value_policy::reference_internal),
      py::cpp_function([member, what, finite](C& c, const ArrayLike& v) { c.*member = as_fixed<M>(v, what, finite); }),
      (doc + " -- a writable view: x." + name + "[i] = v changes x").c_str());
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

namespace pybind11::detail {
/// perimeter::python::ArrayLike: any object, converted by the function
/// itself (so that errors name the argument).
template <>
struct type_caster<perimeter::python::ArrayLike> {
  PYBIND11_TYPE_CASTER(perimeter::python::ArrayLike, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const perimeter::python::ArrayLike& v, return_value_policy, handle) {
    return v.obj.inc_ref();
  }
};
template <>
struct type_caster<perimeter::python::Real> {
  PYBIND11_TYPE_CASTER(perimeter::python::Real, const_name("float"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const perimeter::python::Real& v, return_value_policy, handle) { return v.obj.inc_ref(); }
};
template <>
struct type_caster<perimeter::python::Integer> {
  PYBIND11_TYPE_CASTER(perimeter::python::Integer, const_name("int"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const perimeter::python::Integer& v, return_value_policy, handle) { return v.obj.inc_ref(); }
};
}  // namespace pybind11::detail
