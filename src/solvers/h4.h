// H4: the pinhole homography from 4 correspondences (λ1 = λ2 = 0).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// H with p2 ~ H p1 for p = (x_n, y_n, 1) (the points are taken as undistorted). Uses exactly
// the first 4 points; returns 0 if there are fewer or if three of them are (nearly) collinear
// in either image, else 1. lambda1 = lambda2 = 0, H has unit Frobenius norm.
int h4(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models);

}  // namespace radmatch
