// The division model in other tools' lens models, fitted over the image:
//   OpenCV / Brown–Conrady (radial part): a pinhole camera K = [f 0 cx; 0 f cy; 0 0 1] and
//   x_d = x_u (1 + k1 r² + k2 r⁴ + k3 r⁶) on focal-normalised coordinates, r = |x_u|;
//   OpenCV's rational model (CALIB_RATIONAL_MODEL, 8 coefficients k1 k2 p1 p2 k3 k4 k5 k6):
//   x_d = x_u (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶), which carries strong
//   barrel distortion that no polynomial of three terms does (at λ = −0.3 over 1200×900: RMS
//   under 0.001 px, against 3.6 px for k1..k3), and COLMAP's FULL_OPENCV camera the same;
//   COLMAP RADIAL (f, cx, cy, k1, k2) and OPENCV (fx, fy, cx, cy, k1, k2, p1, p2), the
//   polynomial with k3 = 0 — all with COLMAP's pixel origin (the top-left pixel's centre is
//   (0.5, 0.5)).
// The k's are the least-squares fit, in distorted pixels, of that model to the division
// model at a regular grid of points over the whole image (so every pixel weighs the same).
#pragma once

#include <string>

#include "camera/division_model.h"

namespace radmatch::imaging {

struct BrownConradyFit {
  double focal_px = 0.0;  // the focal length the k's belong to
  int coefficients = 3;   // 2 or 3 (k3 = 0 with 2), or 6: the rational model (k4..k6 the denominator)
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;
  double k4 = 0.0, k5 = 0.0, k6 = 0.0;
  bool rational() const { return coefficients == 6; }
  double rms_px = 0.0, max_px = 0.0;  // fit error over the image, distorted pixels
  int samples = 0;                    // grid points (those where the division model is invertible)
};

// coefficients: 2 or 3 (the polynomial), 6 (the rational model). Throws InputError when too few
// image points have an ideal position.
BrownConradyFit fit_brown_conrady(const DivisionCamera& camera, double focal_px, int coefficients);

// Distorted pixel of an ideal pixel under the fitted model (OpenCV's distortion).
Eigen::Vector2d brown_conrady_distort(const DivisionCamera& camera, const BrownConradyFit& fit,
                                      const Eigen::Vector2d& ideal_px);

// File texts. `focal_nominal`: no focal length was given and f = the scale s was used.
std::string opencv_yaml(const DivisionCamera& camera, const BrownConradyFit& fit, bool focal_nominal);
std::string colmap_cameras_txt(const DivisionCamera& camera, const BrownConradyFit& fit, bool focal_nominal,
                               const std::string& model);  // "FULL_OPENCV" (a rational fit), "RADIAL" or "OPENCV"

}  // namespace radmatch::imaging
