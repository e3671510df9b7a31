// F9λ1λ2: the fundamental matrix and one division-model parameter per image from nine
// correspondences — the minimal problem of Kukelova & Pajdla, "Two minimal problems for cameras
// with radial distortion", §3.2 (up to 24 solutions).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// x1[i] ↔ x2[i] are distorted normalised points (the first 9 are used). Appends every real
// solution (F with p2ᵀ F p1 = 0, unit Frobenius norm, rank 2; lambda1 for image 1, lambda2 for
// image 2) to *models after clearing it, and returns their number. Solutions with |λ| > 10 are
// discarded. Degenerate samples (repeated or collinear points, planar scenes, F33 ≈ 0) give
// 0 solutions or finite ones, never NaN.
int f9l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models);

}  // namespace radmatch
