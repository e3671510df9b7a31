// Many pairs of views of one camera, each pair with its own F or H, and one λ for all of them:
// the joint Levenberg–Marquardt refinement of the pooled estimate (`calibrate` on a folder whose
// views share too few points for tracks, e.g. chessboard photos). Each pair's model is a
// nuisance; the shared λ sees every pair's information, so pairs that alone leave λ loose (a
// small board, a small rotation) still narrow it (Fitzgibbon 2001 §5: one λ over many views).
// The residuals are refine.h's (geometry/pixel_error.h, pixels of the distorted images) under a
// Huber loss, F on the rank-2 manifold and H on the unit sphere in R⁹, as refine_model has them.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "geometry/lambda_range.h"
#include "geometry/model_kind.h"
#include "geometry/two_view_data.h"

namespace radmatch {

// One pair: its correspondences (normalised distorted points, geometry/two_view_data.h) and the
// model they start from (p2ᵀ M p1 = 0 for F, p2 ~ M p1 for H, on the lifted points).
// plane_to_image: image 1 is a plane itself (a chessboard's grid in its own units), not a view:
// its λ is 0, the model an H, and only image 2 has the lens.
struct PooledPair {
  TwoViewData data;
  ModelKind kind = ModelKind::H;
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  bool plane_to_image = false;
};

struct PooledRefineOptions {
  double loss_scale_px = 2.0;  // Huber scale on the pixel residuals
  int max_iterations = 100;
  LambdaRange lambda_range;
  bool lambda_sigma = true;  // compute PooledRefinement::lambda_sigma
};

struct PooledRefinement {
  bool usable = false;  // Ceres ran, the result is finite and λ inside the range
  double lambda = 0.0;
  std::vector<Eigen::Matrix3d> models;  // per pair, unit Frobenius norm
  // λ's standard deviation from the joint covariance (ceres::Covariance over every pair's model
  // on its manifold and λ), scaled by the residual variance per degree of freedom (one per F
  // correspondence, two per H correspondence, as refine_model counts them). Infinite when the
  // covariance is rank-deficient: the pairs together do not determine λ.
  std::optional<double> lambda_sigma;
  double final_cost = 0.0;  // ½ Σ ρ(|r|²)
  double rms_px = 0.0;      // of the four residuals of each correspondence
  int correspondences = 0;
  int iterations = 0;
};

// Refines the pairs' models and one λ from `lambda0`. Pairs with no correspondences are left out
// (their model returned unchanged).
PooledRefinement refine_pooled(std::span<const PooledPair> pairs, double lambda0, const PooledRefineOptions& options);

}  // namespace radmatch
