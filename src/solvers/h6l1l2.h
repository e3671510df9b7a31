// H6λ1λ2: a homography and a distortion parameter per image from 6 points (Kukelova, Heller,
// Bujnak, Pajdla, "Radial distortion homography", CVPR 2015, §4).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// H, λ1, λ2 with p2 ~ H p1, p_i = (x_n, y_n, 1 + λ_i|x_n|²). Uses exactly the first 6 points
// (non-minimal: 12 equations for 10 degrees of freedom); returns up to 2 real solutions (H of
// unit Frobenius norm), 0 on fewer points or a degenerate sample.
int h6l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models);

}  // namespace radmatch
