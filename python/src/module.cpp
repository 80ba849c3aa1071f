// SPDX-License-Identifier: MIT
// The extension module perimeter._perimeter (re-exported by perimeter/__init__.py).
#include "common.hpp"

#include "perimeter/curve/expression.hpp"

PYBIND11_MODULE(_perimeter, m) {
  namespace py = pybind11;
  using namespace perimeter;
  m.doc() =
      "perimeter: decentralized perimeter surveillance with teams of aerial robots\n"
      "(Pimenta et al. 2013) -- the C++ library, with numpy arrays in and out.";

  // Bad input (scenario, arguments): the C++ message, unchanged (the CLI
  // prints the same text after "error: ").
  auto& input_error = py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  input_error.attr("__doc__") =
      "Bad user input (scenario, positions, API arguments). The message names the file, line or\n"
      "field and what was expected -- the same text as the CLI's `error: <message>`.";
  // Registered last, so tried first: an ExpressionError is also an InputError.
  auto& expression_error =
      py::register_exception<curve::ExpressionError>(m, "ExpressionError", input_error.ptr());
  expression_error.attr("__doc__") = "An expression that does not parse (a perimeter.InputError).";

  python::bind_curve(m);
  python::bind_control(m);
  python::bind_dynamics(m);
  python::bind_sim(m);
  python::bind_run_folder(m);
}
