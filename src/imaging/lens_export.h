// The division model in other tools' lens models, fitted over the image:
//   OpenCV / Brown–Conrady (radial part): a pinhole camera K = [f 0 cx; 0 f cy; 0 0 1] and
//   x_d = x_u (1 + k1 r² + k2 r⁴ + k3 r⁶) on focal-normalised coordinates, r = |x_u|;
//   COLMAP RADIAL (f, cx, cy, k1, k2) and OPENCV (fx, fy, cx, cy, k1, k2, p1, p2), the same
//   polynomial with k3 = 0 and COLMAP's pixel origin (the top-left pixel's centre is (0.5, 0.5)).
// The k's are the least-squares fit, in distorted pixels, of that polynomial to the division
// model at a regular grid of points over the whole image (so every pixel weighs the same).
#pragma once

#include <string>

#include "camera/division_model.h"

namespace radmatch::imaging {

struct BrownConradyFit {
  double focal_px = 0.0;  // the focal length the k's belong to
  int coefficients = 3;   // 2 or 3 (k3 = 0 with 2)
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;
  double rms_px = 0.0, max_px = 0.0;  // fit error over the image, distorted pixels
  int samples = 0;                    // grid points (those where the division model is invertible)
};

// coefficients: 2 or 3. Throws InputError when too few image points have an ideal position.
BrownConradyFit fit_brown_conrady(const DivisionCamera& camera, double focal_px, int coefficients);

// Distorted pixel of an ideal pixel under the fitted polynomial (OpenCV's distortion).
Eigen::Vector2d brown_conrady_distort(const DivisionCamera& camera, const BrownConradyFit& fit,
                                      const Eigen::Vector2d& ideal_px);

// File texts. `focal_nominal`: no focal length was given and f = the scale s was used.
std::string opencv_yaml(const DivisionCamera& camera, const BrownConradyFit& fit, bool focal_nominal);
std::string colmap_cameras_txt(const DivisionCamera& camera, const BrownConradyFit& fit, bool focal_nominal,
                               const std::string& model);  // "RADIAL" or "OPENCV"

}  // namespace radmatch::imaging
