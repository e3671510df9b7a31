// F7: the pinhole fundamental matrix from 7 correspondences (λ1 = λ2 = 0).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// F with p2ᵀ F p1 = 0 for p = (x_n, y_n, 1) (the points are taken as undistorted). Uses exactly
// the first 7 points; returns the 1–3 real solutions (unit Frobenius norm, rank 2), or 0 if
// there are fewer points or the 7×9 constraint matrix has rank < 7 (repeated points, points on
// a plane, ...). lambda1 = lambda2 = 0.
int f7(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models);

}  // namespace radmatch
