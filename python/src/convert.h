// The edge between Python and the library: numpy arrays to points and images and back, the
// report's JSON to Python objects, keyword arguments read one by one with errors naming them.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace radmatch::python {

namespace py = pybind11;

// An N×2 array-like of finite numbers (anything numpy converts) as points; ValueError naming
// `name` for another shape or a non-finite entry.
std::vector<Eigen::Vector2d> points_from(const py::handle& points, const std::string& name);

// Points back as an N×2 float64 array; rows where `valid` is false are NaN.
py::array_t<double> points_to(const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& valid);

py::array_t<double> matrix_to(const Eigen::Matrix3d& m);

// A (width, height) pair of positive integers; ValueError naming `name` otherwise.
std::pair<int, int> size_from(const py::handle& size, const std::string& name);

// An image array (H×W or H×W×C with C in 1..4; uint8, uint16 or float32) as a cv::Mat that
// shares its memory (the array must outlive it); ValueError naming `name` otherwise.
cv::Mat mat_view(const py::array& image, const std::string& name);
// A copy of `image` as a numpy array (H×W for one channel, else H×W×C).
py::array mat_to(const cv::Mat& image);

// The report as Python objects (dict, list, float, int, str, bool, None): through its text,
// so the numbers are the JSON file's exactly.
py::object json_to(const nlohmann::json& value);

// The Python name of the types keyword arguments are read as, for messages.
template <typename T>
const char* python_type_name() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T>) return "int";
  else if constexpr (std::is_floating_point_v<T>) return "float";
  else if constexpr (std::is_same_v<T, std::string>) return "str";
  else return "a pair of numbers";
}

// Keyword arguments taken one by one: take() removes a key and converts it (TypeError naming
// it when it has the wrong type); finish() refuses the keys nobody took, as Python does.
class Kwargs {
 public:
  Kwargs(const py::kwargs& kwargs, std::string function);

  template <typename T>
  std::optional<T> take(const char* key) {
    if (!kwargs_.contains(key)) return std::nullopt;
    py::object value = kwargs_[key];
    PyDict_DelItemString(kwargs_.ptr(), key);
    if (value.is_none()) return std::nullopt;
    try {
      return value.cast<T>();
    } catch (const py::cast_error&) {
      throw py::type_error(function_ + "(): " + key + ": expected " + python_type_name<T>() + ", got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    }
  }
  template <typename T>
  void take_into(const char* key, T* target) {
    if (auto v = take<T>(key)) *target = *v;
  }
  py::object take_object(const char* key);
  void finish() const;

 private:
  py::dict kwargs_;
  std::string function_;
};

}  // namespace radmatch::python
