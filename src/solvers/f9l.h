// F9λ: the fundamental matrix and one distortion parameter λ shared by both images, from 9 or
// more correspondences, as the quadratic eigenvalue problem of Fitzgibbon 2001 (Algorithm 1,
// §4 and Appendix A).
//
// With p = x + λz, z = (0, 0, |x|²), the constraint p2ᵀ F p1 = 0 is (D1 + λD2 + λ²D3) f = 0 on
// f = F row-major. Exactly 9 points: the 9×9 design matrices; more: the least-squares form
// premultiplied by D1ᵀ. At most 6 finite solutions (see f9l.cpp); complex, infinite and
// |λ| > 10 eigenvalues are discarded. Each F is truncated to rank 2 and has unit Frobenius norm.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// x1[i] ↔ x2[i]: distorted normalised points of images 1 and 2 (at least 9; all are used).
// Clears *models, appends every real solution (lambda1 = lambda2 = λ), returns their count;
// 0 on fewer than 9 points or a degenerate sample.
int f9l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models);

}  // namespace radmatch
