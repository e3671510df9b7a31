// The division model on numpy arrays: points both ways (normalised or pixels), images undistorted
// and distorted as `radmatch undistort` / `distort` warp them, and images read as the tool reads
// them.
#pragma once

#include <pybind11/pybind11.h>

namespace radmatch::python {

void bind_camera(pybind11::module_& m);

}  // namespace radmatch::python
