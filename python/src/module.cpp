// isusim._isusim: the Python extension, a thin layer over the library. The
// pure-Python package (python/isusim/) wraps it; see python/README.md for the
// API. Summaries cross as the same JSON text the command line prints with
// --json; tables as NumPy arrays keyed by the CSV column names; InputError and
// NumericalError carry the library's messages. One binding file per layer of
// the library (bind_<layer>.cpp), as src/ is laid out.
#include <pybind11/pybind11.h>

#include "isusim/core/error.h"

namespace py = pybind11;

namespace isusim::python {
void bind_config(py::module_& m);
void bind_studies(py::module_& m);
void bind_vehicle(py::module_& m);
void bind_io(py::module_& m);
void bind_transient(py::module_& m);
void bind_design(py::module_& m);
void bind_fmu(py::module_& m);
}  // namespace isusim::python

PYBIND11_MODULE(_isusim, m) {
  m.doc() = "isusim: hydropneumatic in-arm suspension unit (ISU) damping model (C++ core)";

  auto input_error = py::register_exception<isusim::InputError>(m, "InputError", PyExc_ValueError);
  auto numerical_error = py::register_exception<isusim::NumericalError>(m, "NumericalError", PyExc_RuntimeError);
  auto output_error = py::register_exception<isusim::OutputError>(m, "OutputError", PyExc_OSError);
  input_error.attr("__module__") = "isusim";
  output_error.attr("__module__") = "isusim";
  output_error.attr("__doc__") = "An output file could not be written; the earlier file of that name is left as it was.";
  numerical_error.attr("__module__") = "isusim";
  input_error.attr("__doc__") = "Bad input: names the parameter, its value with unit, and what is allowed.";
  numerical_error.attr("__doc__") = "A computation failed although the input was accepted.";

  isusim::python::bind_config(m);
  isusim::python::bind_studies(m);
  isusim::python::bind_vehicle(m);
  isusim::python::bind_io(m);
  isusim::python::bind_transient(m);
  isusim::python::bind_design(m);
  isusim::python::bind_fmu(m);
}
