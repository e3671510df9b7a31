// What every two-view minimal solver returns: one real solution.
#pragma once

#include <Eigen/Core>

namespace radmatch {

// M is F (p2ᵀ F p1 = 0) or H (p2 ~ H p1) on the homogeneous undistorted normalised points
// p_i = (x_n, y_n, 1 + λ_i|x_n|²) of each image, scaled to unit Frobenius norm.
// Solvers with one shared λ set lambda1 = lambda2; pinhole solvers set both to 0.
struct TwoViewModel {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  double lambda1 = 0.0;
  double lambda2 = 0.0;
};

}  // namespace radmatch
