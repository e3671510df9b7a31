// radmatch.estimate (correspondences in numpy arrays) and radmatch.pair (two image files):
// the library's estimate_two_view and match_pair_files, their results as the JSON report's dict.
#pragma once

#include <pybind11/pybind11.h>

namespace radmatch::python {

void bind_estimate(pybind11::module_& m);

}  // namespace radmatch::python
