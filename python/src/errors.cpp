#include "errors.h"

#include <string>

#include "imaging/warp_geometry.h"
#include "io/errors.h"

namespace radmatch::python {

namespace py = pybind11;

namespace {

// The keyword argument that sets a library option (the library's option names are words
// joined by '_', as keyword arguments are); the thresholds of F and H are estimate's and
// pair's one `threshold`.
std::string keyword_of(const std::string& option) {
  if (option == "f_threshold" || option == "h_threshold") return "threshold";
  return option;
}

}  // namespace

void bind_errors(py::module_& m) {
  // Kept for the life of the process (never released at interpreter shutdown).
  static PyObject* const input_error = py::exception<InputError>(m, "InputError", PyExc_ValueError).release().ptr();
  static PyObject* const io_error = py::exception<IoError>(m, "IoError", PyExc_OSError).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const OptionError& e) {
      PyErr_SetString(input_error, (keyword_of(e.option) + ": " + e.what()).c_str());
    } catch (const imaging::FitError& e) {
      py::set_error(input_error,
                    e.message([](imaging::FitMode f) { return std::string("fit='") + imaging::fit_mode_name(f) + "'"; })
                        .c_str());
    } catch (const InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io_error, e.what());
    }
  });
}

}  // namespace radmatch::python
