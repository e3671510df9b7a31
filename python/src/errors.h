// The library's errors as Python exceptions (io/errors.h): InputError → radmatch.InputError
// (a ValueError), IoError → radmatch.IoError (an OSError), with the messages the command line
// prints, an option named by its keyword argument instead of its flag.
#pragma once

#include <pybind11/pybind11.h>

namespace radmatch::python {

void bind_errors(pybind11::module_& m);

}  // namespace radmatch::python
