// H5λ: a homography and one distortion parameter shared by both images, from 5 points
// (Fitzgibbon 2001, §5 "Algorithm 2"), as a quadratic eigenvalue problem.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// H and λ with p2 ~ H p1 for p = (x_n, y_n, 1 + λ|x_n|²) in both images. Uses exactly the first
// 5 points (10 equations for 8 + 1 degrees of freedom, solved in the least-squares sense); returns
// every real solution with |λ| ≤ 10 (at most 9), lambda1 = lambda2 = λ, H of unit Frobenius norm.
// Returns 0 on fewer than 5 points or a degenerate sample (repeated points, rank-deficient data).
int h5l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models);

}  // namespace radmatch
