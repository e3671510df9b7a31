// Geometry of image warps by the division model: where each output pixel comes from, and how
// large the output canvas is (the --fit modes).
//
// Two planes share one camera (size, centre c, scale s, λ): the distorted plane (the pixels of
// a photograph) and the ideal plane (where the pinhole camera would have imaged the same rays),
// related by undistort/distort of the division model with the same c and s. Near c both planes
// have the same scale, so "scale at the centre" is kept by construction.
//   Undistort: source = distorted image, output = a window of the ideal plane.
//   Distort:   source = ideal image, output = a window of the distorted plane (the exact inverse).
// An output window is an integer offset o and a size: output pixel q shows plane point q + o.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "camera/division_model.h"
#include "io/errors.h"

namespace radmatch::imaging {

enum class WarpDirection { Undistort, Distort };

// crop: the largest rectangle of the output plane with no empty pixels;
// full: every source pixel is kept (corners of the canvas may be empty);
// same: the source size and position (offset 0).
enum class FitMode { Crop, Full, Same };

std::optional<FitMode> parse_fit_mode(std::string_view name);
const char* fit_mode_name(FitMode fit);

// A fit mode that cannot be applied to a distortion. what() names the modes neutrally ("full
// fit: ..."); message() lets a front end name them in its own terms (e.g. by its options).
struct FitError : InputError {
  enum class Reason { NoInverseAtCorners, CanvasTooLarge, NothingVisible };
  FitError(FitMode fit, Reason reason, std::string distortion, int canvas_width = 0, int canvas_height = 0);
  std::string message(const std::function<std::string(FitMode)>& name) const;
  FitMode fit;
  Reason reason;
  std::string distortion;  // the camera, as text
  int canvas_width, canvas_height;  // CanvasTooLarge: the canvas it would need
};

struct WarpSpec {
  DivisionCamera camera;  // the source image's size, with the distortion's centre, scale and λ
  WarpDirection direction = WarpDirection::Undistort;
  FitMode fit = FitMode::Same;
};

struct OutputFrame {
  int width = 0, height = 0;
  Eigen::Vector2i offset = Eigen::Vector2i::Zero();  // output pixel q shows plane point q + offset
};

// The largest output canvas side, as a multiple of the source side: `full` beyond it is refused
// (the distortion is nearly singular inside the image), `crop` searches no further.
inline constexpr int kMaxCanvasFactor = 3;

// The per-pixel map from the output plane to the source, in a form cheap enough for every pixel:
// false where the division model has no inverse (the position is then unset).
struct PlaneToSource {
  double cx, cy, s, inv_s, lambda;
  bool undistort;  // plane = ideal (source distorted), else plane = distorted (source ideal)

  explicit PlaneToSource(const WarpSpec& spec)
      : cx(spec.camera.center.x()), cy(spec.camera.center.y()), s(spec.camera.scale), inv_s(1.0 / spec.camera.scale),
        lambda(spec.camera.lambda), undistort(spec.direction == WarpDirection::Undistort) {}

  bool operator()(double px, double py, double& sx, double& sy) const {
    const double u = (px - cx) * inv_s, v = (py - cy) * inv_s;
    const double r2 = u * u + v * v;
    double g;
    if (undistort) {
      // distort the ideal point: x = p·2/(1 + √(1 − 4λ|p|²)) (division_model.h)
      const double disc = 1.0 - 4.0 * lambda * r2;
      if (!(disc >= 0.0)) return false;
      g = 2.0 / (1.0 + std::sqrt(disc));
    } else {
      // undistort the distorted point: p = x/(1 + λ|x|²), only before the fold for λ > 0
      const double d = 1.0 + lambda * r2;
      if (!(d > 0.0) || (lambda > 0.0 && lambda * r2 > 1.0)) return false;
      g = 1.0 / d;
    }
    sx = cx + s * g * u;
    sy = cy + s * g * v;
    return true;
  }
};

// Source pixel position seen at output-plane point `plane_px`, or nothing where the division
// model has no inverse. Does not check that the position lies inside the source.
std::optional<Eigen::Vector2d> source_position(const WarpSpec& spec, const Eigen::Vector2d& plane_px);

// The output-plane point where source pixel `source_px` lands, or nothing outside the domain.
std::optional<Eigen::Vector2d> plane_position(const WarpSpec& spec, const Eigen::Vector2d& source_px);

// Whether a source position lies on the source image (its pixel area, edges included).
inline bool inside_source(const DivisionCamera& cam, double x, double y) {
  return x >= -0.5 && y >= -0.5 && x <= cam.width - 0.5 && y <= cam.height - 0.5;
}

// The output window of the spec's fit mode. Throws InputError when it cannot exist (`full` for
// a distortion that is singular inside the image or needs a canvas over kMaxCanvasFactor times
// the source; `crop` when no output pixel sees the source).
OutputFrame fit_output_frame(const WarpSpec& spec);

// The centre of the distortion in output pixels.
inline Eigen::Vector2d output_center(const WarpSpec& spec, const OutputFrame& frame) {
  return spec.camera.center - frame.offset.cast<double>();
}

}  // namespace radmatch::imaging
