#include "camera.h"

#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <string>
#include <vector>

#include "camera/division_model.h"
#include "convert.h"
#include "imaging/image_file.h"
#include "imaging/remap_table.h"
#include "imaging/warp_image.h"
#include "io/errors.h"

namespace radmatch::python {

namespace {

// Points through the division model: normalised when `size` is None, else pixels of an image
// of that size (centre `center`, default the image centre). NaN rows outside the model's domain.
py::array_t<double> map_points(const py::handle& points, double lambda, const py::object& size,
                               const py::object& center, bool undistort_points) {
  const std::vector<Eigen::Vector2d> x = points_from(points, "points");
  std::vector<Eigen::Vector2d> out(x.size(), Eigen::Vector2d::Zero());
  std::vector<bool> valid(x.size(), false);
  if (size.is_none()) {
    if (!center.is_none()) throw py::value_error("center: needs the image size (size=(width, height))");
    for (size_t i = 0; i < x.size(); ++i) {
      const auto p = undistort_points ? undistort(x[i], lambda) : distort(x[i], lambda);
      if (p) out[i] = *p;
      valid[i] = p.has_value();
    }
  } else {
    const auto [w, h] = size_from(size, "size");
    std::optional<Eigen::Vector2d> c;
    if (!center.is_none()) c = points_from(py::make_tuple(center), "center")[0];
    const DivisionCamera camera = DivisionCamera::for_image(w, h, lambda, c);
    for (size_t i = 0; i < x.size(); ++i) {
      const auto p = undistort_points ? camera.undistort_px(x[i]) : camera.distort_px(x[i]);
      if (p) out[i] = *p;
      valid[i] = p.has_value();
    }
  }
  return points_to(out, valid);
}

py::array warp(const py::array& image, double lambda, const std::string& fit, const py::object& center,
               const std::string& interp, imaging::WarpDirection direction) {
  const cv::Mat source = mat_view(image, "image");
  imaging::WarpSpec spec;
  std::optional<Eigen::Vector2d> c;
  if (!center.is_none()) c = points_from(py::make_tuple(center), "center")[0];
  spec.camera = DivisionCamera::for_image(source.cols, source.rows, lambda, c);
  spec.direction = direction;
  const auto fit_mode = imaging::parse_fit_mode(fit);
  if (!fit_mode) throw OptionError("fit", "expected one of crop, full, same, got '" + fit + "'");
  spec.fit = *fit_mode;
  const auto interpolation = imaging::parse_interpolation(interp);
  if (!interpolation) throw OptionError("interp", "expected one of linear, cubic, lanczos, got '" + interp + "'");
  cv::Mat warped;
  {
    py::gil_scoped_release release;
    warped = imaging::warp_image(source, spec, *interpolation).image;
  }
  return mat_to(warped);
}

const char* const kWarpOptions =
    "lam: λ in normalised units (λ_px = λ/s², s = max(W, H)/2), negative = barrel. fit: 'same' (the source size), "
    "'crop' (the largest rectangle without empty pixels) or 'full' (every source pixel kept); center: the "
    "distortion centre (x, y) in pixels (default the image centre); interp: 'linear', 'cubic' or 'lanczos'. "
    "image: H×W or H×W×C, uint8, uint16 or float32 (channels in any order). The pixels are those "
    "`radmatch undistort` writes for the same options.";

}  // namespace

void bind_camera(py::module_& m) {
  for (const bool forward : {true, false}) {
    m.def(
        forward ? "undistort_points" : "distort_points",
        [forward](const py::handle& points, double lam, const py::object& size, const py::object& center) {
          return map_points(points, lam, size, center, forward);
        },
        py::arg("points"), py::arg("lam"), py::kw_only(), py::arg("size") = py::none(), py::arg("center") = py::none(),
        forward ? "undistort_points(points, lam, *, size=None, center=None) -> N×2 array\n\nThe division model's "
                  "undistortion p = x/(1 + λ|x|²) of N×2 points: normalised (x − c)/s without size, else pixels of an "
                  "image of size (W, H) with centre `center` (default ((W−1)/2, (H−1)/2)). NaN rows outside the "
                  "model's domain."
                : "distort_points(points, lam, *, size=None, center=None) -> N×2 array\n\nThe inverse of "
                  "undistort_points (the root continuous with r = r_p at λ = 0); NaN rows where it has none.");
  }
  for (const auto direction : {imaging::WarpDirection::Undistort, imaging::WarpDirection::Distort}) {
    const bool forward = direction == imaging::WarpDirection::Undistort;
    const std::string doc =
        forward ? "undistort(image, lam, *, fit='same', center=None, interp='linear') -> image\n\nStraight lines "
                  "back: the image with the division-model distortion removed. "
                : "distort(image, lam, *, fit='same', center=None, interp='linear') -> image\n\nThe exact inverse "
                  "of undistort: applies the distortion. ";
    m.def(
        forward ? "undistort" : "distort",
        [direction](const py::array& image, double lam, const std::string& fit, const py::object& center,
                    const std::string& interp) { return warp(image, lam, fit, center, interp, direction); },
        py::arg("image"), py::arg("lam"), py::kw_only(), py::arg("fit") = "same", py::arg("center") = py::none(),
        py::arg("interp") = "linear", (doc + kWarpOptions).c_str());
  }
  m.def(
      "read_image",
      [](const std::filesystem::path& file) {
        const std::string path = file.string();
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = imaging::decode_image(imaging::read_file_bytes(path), path);
        }
        return mat_to(image);
      },
      py::arg("path"),
      "read_image(path) -> image\n\nAn image file as `radmatch undistort` reads it: as stored (bit depth and "
      "channels kept, OpenCV's BGR order, no EXIF rotation).");
}

}  // namespace radmatch::python
