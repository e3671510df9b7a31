// Levenberg–Marquardt refinement (Ceres) of F or H together with the distortion, on a set of
// correspondences, minimising the pixel residuals of geometry/pixel_error.h under a robust loss.
// F keeps rank 2 on a manifold of its nine entries, F = U diag(s1, s2, 0) Vᵀ with a tangent of
// two rotations and s2/s1 (the orthonormal representation, as a local chart); H lives on the
// unit sphere in R⁹. With focal lengths (the E family) F = K2⁻ᵀ E K1⁻¹ and E lives on the
// essential manifold E = U diag(1, 1, 0) Vᵀ (five parameters). λ is one parameter (shared), two
// (separate) or held at zero (none).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "geometry/lambda_range.h"
#include "geometry/model_kind.h"
#include "geometry/two_view_data.h"
#include "geometry/two_view_model.h"

namespace radmatch {

struct RefineOptions {
  ModelKind kind = ModelKind::F;
  DistortionMode distortion = DistortionMode::Shared;
  int max_iterations = 50;
  double loss_scale_px = 1.0;  // Huber loss scale on the pixel residuals; ≤ 0: plain least squares
  LambdaRange lambda_range;
  // Also the standard deviation of λ at the result (RefineSummary::lambda_sigma).
  bool lambda_sigma = false;
  // With lambda_sigma: also λ's linearised change when the distortion centres move
  // (RefineSummary::lambda_center_sigma), in normalised units, along x and along y, in
  // quadrature: center_shift both centres together (the common part: one lens's centre off
  // the image centre, the same in both images), center_shift_own each image's centre alone
  // (its own part: two cameras' principal points differ, EuRoC's rig's by (12.8, 6.9) px).
  // 0: that part not computed. A centre in center_known does not move.
  double center_shift = 0.0;
  double center_shift_own = 0.0;
  std::array<bool, 2> center_known{false, false};
  // Also for separate λ's (else their centre part is not computed).
  bool center_separate = false;
  // With lambda_sigma: also how far λ moves when the distortion gets a second radial term
  // (RefineSummary::radial_misfit), the test of a lens the one-parameter model misfits.
  bool radial_misfit = false;
  // The E family (kind F): the focal lengths (f1, f2) in normalised units. The model's M is
  // still the F of the lifted points, but it is refined as F = K2⁻ᵀ E K1⁻¹ (K = diag(f, f, 1))
  // with E on the manifold of essential matrices (five parameters) and the result is an F
  // that is exactly such an E in disguise.
  std::optional<Eigen::Vector2d> focal;
  // With lambda_sigma: also each correspondence's leave-one-out move of λ
  // (RefineSummary::lambda_influence).
  bool lambda_influence = false;

  // The refinement of a family's model: Huber scale at its inlier threshold.
  static RefineOptions for_family(ModelKind kind, DistortionMode distortion, double threshold_px,
                                  const LambdaRange& range, int max_iterations) {
    RefineOptions o;
    o.kind = kind;
    o.distortion = distortion;
    o.max_iterations = max_iterations;
    o.loss_scale_px = threshold_px;
    o.lambda_range = range;
    return o;
  }
};

struct RefineSummary {
  bool usable = false;  // Ceres ran and the result is finite
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  // With RefineOptions::lambda_sigma and distortion: the standard deviations of (λ1, λ2) from
  // the covariance of the estimate at the optimum, (JᵀJ)⁻¹ over all parameters (on their
  // manifolds) scaled by the residual variance σ̂² = Σr² / (residuals − parameters). Infinite
  // when JᵀJ is singular in λ's direction: the data do not determine λ.
  std::optional<Eigen::Vector2d> lambda_sigma;
  // With RefineOptions::lambda_sigma and separate λ's: the standard deviation of λ1 − λ2, by
  // the same covariance (with its off-diagonal term).
  std::optional<double> lambda_difference_sigma;
  // With RefineOptions::center_shift: the two changes of λ (along x, along y) combined in
  // quadrature, (JᵀJ)⁻¹ Jᵀ Δr for the residuals' change Δr; infinite when not finite.
  std::optional<Eigen::Vector2d> lambda_center_sigma;
  // With center_shift_own: each image's own part (row i: image i + 1's centre alone, its x and
  // y moves in quadrature; columns λ1, λ2), included in lambda_center_sigma.
  std::optional<Eigen::Matrix2d> lambda_center_sigma_images;
  // With RefineOptions::radial_misfit: the division model with a second term,
  // p = x / (1 + λ r² + μ r⁴), linearised at the result (μ = 0): ∂r/∂μ = Σ_images r_i² ∂r/∂λ_i
  // exactly (μ r⁴ acts on a point as λ + μ r² does), the Gauss–Newton step of all parameters
  // with μ free, −(AᵀA)⁻¹Aᵀr̃ for A = [J, J_μ], and μ's standard deviation from the same
  // (AᵀA)⁻¹ scaled by the residual variance. lambda_move: that step's change of (λ1, λ2), how
  // much of λ was the radial structure one λ cannot fit.
  struct RadialMisfit {
    double mu = 0.0, mu_sigma = 0.0;
    Eigen::Vector2d lambda_move = Eigen::Vector2d::Zero();
  };
  std::optional<RadialMisfit> radial_misfit;
  // With RefineOptions::lambda_influence and distortion: for each of the indices (in their
  // order), how far (λ1, λ2) move when that correspondence alone is left out (for a shared λ
  // both the same): Δθ = (JᵀJ)⁻¹ J_qᵀ (I − J_q (JᵀJ)⁻¹ J_qᵀ)⁻¹ r_q, the exact leave-one-out
  // change of the linearised problem for the correspondence's rows J_q, r_q, in λ's units
  // (divided by λ's σ it is Belsley, Kuh & Welsch's DFBETAS, 1980). Empty when JᵀJ cannot be
  // inverted.
  std::vector<Eigen::Vector2d> lambda_influence;
};

// Refines `model` on the correspondences `indices` of `data`. Returns the refined model
// (unit Frobenius norm); on failure the input model is returned and summary->usable is false.
TwoViewModel refine_model(const TwoViewModel& model, const TwoViewData& data, std::span<const int> indices,
                          const RefineOptions& options, RefineSummary* summary = nullptr);

}  // namespace radmatch
