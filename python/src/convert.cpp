#include "convert.h"

#include <cmath>
#include <cstring>
#include <limits>

namespace radmatch::python {

namespace {
std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}
}  // namespace

std::vector<Eigen::Vector2d> points_from(const py::handle& points, const std::string& name) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(name + ": expected an N×2 array of numbers");
  if (a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(name + ": expected an N×2 array of points, got shape " + shape_text(a));
  std::vector<Eigen::Vector2d> out(static_cast<size_t>(a.shape(0)));
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    out[i] = {r(i, 0), r(i, 1)};
    if (!out[i].allFinite()) throw py::value_error(name + ": row " + std::to_string(i) + " is not finite");
  }
  return out;
}

py::array_t<double> points_to(const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& valid) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto w = a.mutable_unchecked<2>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < points.size(); ++i) {
    w(i, 0) = valid[i] ? points[i].x() : nan;
    w(i, 1) = valid[i] ? points[i].y() : nan;
  }
  return a;
}

py::array_t<double> matrix_to(const Eigen::Matrix3d& m) {
  py::array_t<double> a({py::ssize_t{3}, py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w(r, c) = m(r, c);
  return a;
}

std::pair<int, int> size_from(const py::handle& size, const std::string& name) {
  std::pair<int, int> wh{0, 0};
  try {
    wh = size.cast<std::pair<int, int>>();
  } catch (const py::cast_error&) {
    throw py::value_error(name + ": expected (width, height) in pixels, two integers");
  }
  if (wh.first < 1 || wh.second < 1)
    throw py::value_error(name + ": expected a positive width and height, got (" + std::to_string(wh.first) + ", " +
                          std::to_string(wh.second) + ")");
  return wh;
}

cv::Mat mat_view(const py::array& image, const std::string& name) {
  const char kind = image.dtype().kind();
  const py::ssize_t bytes = image.dtype().itemsize();
  const int depth = kind == 'u' && bytes == 1   ? CV_8U
                    : kind == 'u' && bytes == 2 ? CV_16U
                    : kind == 'f' && bytes == 4 ? CV_32F
                                                : -1;
  if (depth < 0)
    throw py::value_error(name + ": expected an image of uint8, uint16 or float32 pixels, got " +
                          std::string(py::str(image.dtype())));
  const int channels = image.ndim() == 2 ? 1 : image.ndim() == 3 ? static_cast<int>(image.shape(2)) : 0;
  if (channels < 1 || channels > 4)
    throw py::value_error(name + ": expected an H×W or H×W×C (C = 1 to 4) image, got shape " + shape_text(image));
  if (!(image.flags() & py::array::c_style))
    throw py::value_error(name + ": the image must be C-contiguous (numpy.ascontiguousarray)");
  return cv::Mat(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_MAKETYPE(depth, channels),
                 const_cast<void*>(image.data()));
}

py::array mat_to(const cv::Mat& image) {
  py::dtype dtype = image.depth() == CV_8U    ? py::dtype::of<uint8_t>()
                    : image.depth() == CV_16U ? py::dtype::of<uint16_t>()
                                              : py::dtype::of<float>();
  std::vector<py::ssize_t> shape = {image.rows, image.cols};
  if (image.channels() > 1) shape.push_back(image.channels());
  py::array out(dtype, shape);
  const cv::Mat continuous = image.isContinuous() ? image : image.clone();
  std::memcpy(out.mutable_data(), continuous.data, continuous.total() * continuous.elemSize());
  return out;
}

py::object json_to(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

Kwargs::Kwargs(const py::kwargs& kwargs, std::string function)
    : kwargs_(kwargs.attr("copy")()), function_(std::move(function)) {}

py::object Kwargs::take_object(const char* key) {
  if (!kwargs_.contains(key)) return py::none();
  py::object value = kwargs_[key];
  PyDict_DelItemString(kwargs_.ptr(), key);
  return value;
}

void Kwargs::finish() const {
  for (const auto& item : kwargs_)
    throw py::type_error(function_ + "() got an unexpected keyword argument '" + std::string(py::str(item.first)) + "'");
}

}  // namespace radmatch::python
