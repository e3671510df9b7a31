// The Python module radmatch._radmatch (python/radmatch/__init__.py re-exports it).
#include <pybind11/pybind11.h>

#include "camera.h"
#include "errors.h"
#include "estimate.h"
#include "solvers.h"

PYBIND11_MODULE(_radmatch, m) {
  m.doc() = "radmatch: two-view geometry with radial lens distortion (the library under the radmatch tool)";
  m.attr("__version__") = RADMATCH_VERSION;
  radmatch::python::bind_errors(m);
  radmatch::python::bind_estimate(m);
  radmatch::python::bind_solvers(m);
  radmatch::python::bind_camera(m);
}
