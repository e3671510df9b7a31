// F8: the normalised 8-point fundamental matrix (λ1 = λ2 = 0), n ≥ 8 points, least squares.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// F with p2ᵀ F p1 = 0 for p = (x_n, y_n, 1) (the points are taken as undistorted), from all
// min(x1.size(), x2.size()) ≥ 8 correspondences: Hartley normalisation, the least-squares
// solution of the linear constraints, rank 2 enforced by SVD. Returns 1, or 0 if there are
// fewer than 8 points or the constraints have rank < 8 (points on a plane, repeated points).
// lambda1 = lambda2 = 0, F has unit Frobenius norm.
int f8(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models);

}  // namespace radmatch
