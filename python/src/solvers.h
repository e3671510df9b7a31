// The minimal solvers: one function per generator of the registry (solvers/registry.h), named as
// it is, plus the calibrated e5 and e6l, on normalised distorted points (x − c)/s.
#pragma once

#include <pybind11/pybind11.h>

namespace radmatch::python {

void bind_solvers(pybind11::module_& m);

}  // namespace radmatch::python
