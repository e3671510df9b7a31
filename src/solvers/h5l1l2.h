// H5λ1λ2: a homography and a distortion parameter per image from 5 correspondences, the minimal
// Gröbner-basis solver of Kukelova, Heller, Bujnak, Pajdla, "Radial distortion homography",
// CVPR 2015, §3. Works for plane-induced and rotation-induced (infinite) homographies alike.
//
// p2 ~ H p1 with p_i = (x, y, 1 + λ_i|x|²). Up to 5 real solutions (λ1, λ2, H); H has unit
// Frobenius norm. The elimination template (13×18, then a 5×5 eigenproblem) was derived for the
// actual coefficient structure by scripts/h5l1l2_template.py (see h5l1l2.cpp).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// x1[i] ↔ x2[i]: distorted normalised points of images 1 and 2; the first 5 are used.
// Clears *models, appends every real solution, returns their count; 0 on fewer than 5 points or
// a degenerate sample.
int h5l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models);

}  // namespace radmatch
