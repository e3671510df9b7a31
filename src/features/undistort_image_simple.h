// A minimal image undistortion for `radmatch pair --draw-undistorted/--undistort` (to be
// unified with src/imaging/ later). Division model, same size as the input, scaled so that
// the corners stay on the corners (a barrel image gets a pincushion-shaped black border).
// Output pixel u ↦ p_n = m·(u − c)/s ↦ x_n = distort(p_n, λ) ↦ sampled at c + s·x_n
// (bilinear), with m = 1/(1 + λ r_c²) and r_c the normalised radius of the farthest corner.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include <Eigen/Core>

#include "camera/division_model.h"

namespace radmatch {

struct SimpleUndistortion {
  DivisionCamera camera;     // of the input image
  double magnification = 1;  // m above
  cv::Mat image;

  // Where a pixel of the input lands in the output (nullopt outside the model's domain).
  std::optional<Eigen::Vector2d> map_point(const Eigen::Vector2d& px) const;
};

SimpleUndistortion undistort_image_simple(const cv::Mat& image, const DivisionCamera& camera);

}  // namespace radmatch
