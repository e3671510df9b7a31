// F10λ1λ2: the fundamental matrix and one division-model parameter per image from ten
// correspondences — the non-minimal 10-point problem of Kukelova, Heller, Bujnak, Fitzgibbon &
// Pajdla, "Efficient solution to the epipolar geometry for radially distorted cameras",
// ICCV 2015 (10 complex solutions; rank 2 is not among its equations).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// x1[i] ↔ x2[i] are distorted normalised points (the first 10 are used). Appends every real
// solution (F with p2ᵀ F p1 = 0, unit Frobenius norm, made rank 2 by zeroing its smallest
// singular value; lambda1 for image 1, lambda2 for image 2) to *models after clearing it, and
// returns their number. Ten points over-determine F (7 dof) and λ1, λ2, so the solver solves
// the ten epipolar constraints without det F = 0: exact for noise-free data (F is then rank 2
// to rounding), and with noise the F it returns is the nearest rank-2 matrix in Frobenius norm
// to the solution, λ1, λ2 unchanged. Solutions with |λ| > 10 are discarded. Degenerate samples
// (repeated or collinear points, non-finite coordinates) give 0 solutions or finite ones,
// never NaN. F33 = 0 is not degenerate here (no entry of F is set to 1).
int f10l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
            std::vector<TwoViewModel>* models);

}  // namespace radmatch
