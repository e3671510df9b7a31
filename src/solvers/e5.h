// E5: the essential matrix of two calibrated pinhole cameras from 5 correspondences (Nistér,
// "An efficient solution to the five-point relative pose problem", PAMI 2004; solved as in
// Stewénius, Engels, Nistér, "Recent developments on direct relative orientation", ISPRS J.
// Photogrammetry 2006: a 10×20 Gauss–Jordan elimination and the eigenvectors of a 10×10 action
// matrix), and its sampled-λ variant for radially distorted images.
//
// Convention: e6l's (e6l.h) with λ = 0. x1[i], x2[i] are points in radmatch's normalised units
// (x_n = (x − c)/s), the pinhole intrinsics are K = diag(f, f, 1) with f = focal_px / s, and E
// acts on the calibrated rays r = (x_n/f, 1):
//     r2ᵀ E r1 = 0,   E ~ [t]×R for X2 = R X1 + t   (F = K2⁻ᵀ E K1⁻¹),
// so the relative pose can be read from E (solvers/relative_pose.h).
//
// Why the action matrix and not Nistér's degree-10 polynomial. Both start from the same 10×20
// elimination; Nistér then eliminates further by hand into a 3×3 matrix of polynomials in z,
// expands its determinant into a degree-10 polynomial and finds its roots (Sturm sequences),
// recovering x, y by back substitution. The expansion into monomial coefficients and the root
// finding of a degree-10 polynomial are where digits go: Stewénius et al. (2006, §4 and Fig. 3)
// measure the Gröbner-basis/action-matrix solver as markedly more stable on noise-free data,
// with fewer outright failures, and the eigenvectors give (x, y, z, 1) directly, without a
// back substitution whose pivots can vanish. Measured here (tests/test_solver_e5.cpp): on
// 10,000 random calibrated scenes the median log10 relative error of E is about −14 and no
// sample loses the true solution.
//
// Up to 10 real solutions, TwoViewModel::M = E with unit Frobenius norm (rank 2 and two equal
// singular values up to rounding), lambda1 = lambda2 = 0 (the λ of the sampled variant below).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"
#include "solvers/sampled_lambda.h"

namespace radmatch {

// The first 5 correspondences are used; focal1, focal2 > 0 are the focal lengths in normalised
// units. Clears *models, appends every real solution, returns their count: 0 on fewer than 5
// points, a non-positive or non-finite focal length, non-finite points or a degenerate sample
// (the 5×9 epipolar system of rank < 5: repeated points, all points at one place, ...).
int e5(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
       double focal2, std::vector<TwoViewModel>* models);

// Points already calibrated (focal = 1): x = x_n / f.
int e5(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models);

// Calibrated rays (any non-zero scale, any direction, e.g. of a wide-angle or spherical camera).
int e5(std::span<const Eigen::Vector3d> rays1, std::span<const Eigen::Vector3d> rays2,
       std::vector<TwoViewModel>* models);

// The sampled-λ generator (Tzamos et al. 2024, see sampled_lambda.h) on top of e5: the sample
// undistorted at each λ of kSampledLambdas = {0, −0.15, −0.30} (normalised units, shared by the
// two images), p = x_n / (1 + λ|x_n|²), and e5 on the rays (p/f, 1); every solution carries the
// λ of its grid point (lambda1 = lambda2 = λ). Points where 1 + λ|x_n|² ≤ 0 make that λ give no
// solution. Clears *models, returns the count (up to 30). `grid` replaces kSampledLambdas when
// given (sampled_lambda_grid: the grid within a plausible range).
int e5_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
                      double focal2, std::vector<TwoViewModel>* models, std::span<const double> grid = kSampledLambdas);

}  // namespace radmatch
