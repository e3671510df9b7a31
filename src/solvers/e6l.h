// E6λ: the essential matrix and one shared division-model parameter λ from 6 correspondences
// of two calibrated cameras (Kukelova & Pajdla, "Two minimal problems for cameras with radial
// distortion", §3.1), as a floating-point Gröbner-basis (action matrix) solver.
//
// Convention. x1[i], x2[i] are DISTORTED points in radmatch's normalised units (x_n = (x − c)/s,
// centred on the distortion centre c, which is also the principal point; square pixels). The
// pinhole intrinsics in normalised units are K = diag(f, f, 1) with f = focal_px / s. The
// undistorted homogeneous point is p = (x_n, 1 + λ|x_n|²) (λ in normalised units, shared by the
// two images) and E acts on the calibrated rays r = K⁻¹p = (x_n/f, 1 + λ|x_n|²):
//     r2ᵀ E r1 = 0,   i.e.  F = K2⁻ᵀ E K1⁻¹ on the normalised points p,
// with the usual calibrated meaning E ~ [t]×R for X2 = R X1 + t, so the relative pose can be
// read from E. Equivalently, pre-dividing by the focal length (x_c = x_n/f, focal = 1) gives the
// λ of the calibrated coordinates, λ_c = λ f² (and λ_px = λ_c / focal_px²).
//
// Up to 52 solutions (in practice a handful are real). TwoViewModel::M = E with unit Frobenius
// norm, lambda1 = lambda2 = λ (normalised units).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "geometry/two_view_model.h"

namespace radmatch {

// The first 6 correspondences are used; focal1, focal2 > 0 are the focal lengths in normalised
// units. Clears *models, appends every real solution with |λ| ≤ 1e3 (no lens's; the candidates
// beyond are mostly the template's eigenvalues near 0, whose polish diverges), returns their
// count; 0 on fewer than 6 points, a non-positive focal length or a degenerate sample.
int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
        double focal2, std::vector<TwoViewModel>* models);

// Points already calibrated (focal = 1): x = x_n / f, λ in those units.
int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models);

}  // namespace radmatch
