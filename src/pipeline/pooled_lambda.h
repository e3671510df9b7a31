// The pooled estimate of one camera's λ from many pairs of its views (issue 36, item 5): every
// pair keeps its own F or H, all share one λ, refined jointly (refine/pooled_refinement.h). For
// folders whose views share too few points for tracks, unordered or not: chessboard photos,
// where each pair's board is one plane (an H) and one pair alone leaves λ loose when its board
// is small or central, while the pairs together fix it.
//
// How sure λ is, as calibrate says it (calibrate.h): σ from the joint covariance, scaled up when
// the pairs' own λ's scatter more than their σ's allow; the distortion centre as a nuisance (both
// centres of every pair move together: one camera); and the spread of two independent halves of
// the pairs. Not determined when σ > max_lambda_sigma, when the halves
// disagree beyond their σ's, or when fewer than two pairs are usable.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/image_frame.h"
#include "geometry/lambda_range.h"
#include "geometry/model_kind.h"

namespace radmatch {

// One pair of views: its correspondences in pixels (of two views of one size) and the kind of
// model that relates them (H for a plane or a turning camera, F otherwise). plane_to_image: x1
// are not a view's pixels but points of a known plane in its own units (a chessboard's grid,
// corner (i, j) at (i, j)), view1 is −1, and the pair is that plane's H to view2, whose lens
// alone bends it: Zhang's calibration by a planar target (2000) with the division model.
struct PooledPairInput {
  int view1 = 0, view2 = 0;
  std::vector<Eigen::Vector2d> x1, x2;
  ModelKind kind = ModelKind::H;
  bool plane_to_image = false;
  // Views' pairs: F or H chosen by the seed score instead of `kind` (H when its inliers reach
  // PooledLambdaOptions::seed_score_cutoff of F's, as `pair` chooses): an F fitted where a
  // homography explains the points (a turning camera, one plane) is degenerate and absorbs λ.
  bool choose_kind = false;
};

struct PooledLambdaOptions {
  double threshold_px = 3.0;       // each pair's inlier threshold (distorted pixels)
  int min_inliers = 8;             // a pair with fewer inliers is left out
  double max_lambda_sigma = 0.02;  // normalised units
  double centre_sigma = 0.02;      // the lens centre's distance from the image centre, 1 σ, normalised
  LambdaRange lambda_range{-1.0, 0.5};
  double seed_score_cutoff = 0.8;  // PooledPairInput::choose_kind
  uint64_t seed = 0;

  void check() const;  // throws OptionError naming the option
};

struct PooledPairEstimate {
  int view1 = 0, view2 = 0;
  ModelKind kind = ModelKind::H;
  int correspondences = 0, inliers = 0;  // inliers: at the pooled λ (or the pair's own, when not used)
  // The pair's own estimate with λ (the distortion model, however weakly it fixes λ).
  std::optional<double> lambda_alone, lambda_sigma_alone;
  bool used = false;
  std::string failure;  // why not used
  // A used pair's model at the pooled λ (unit norm) on normalised points: image 2's, and image
  // 1's or, for a plane, the plane's points centred on their mean and scaled to an RMS radius of
  // 1/√2. For a plane that is the board-to-view H of Zhang's calibration (board_focal below).
  std::optional<Eigen::Matrix3d> model;
};

struct PooledLambda {
  bool found = false;    // the joint refinement converged on at least two pairs
  std::string failure;   // why not
  double lambda = 0.0;
  std::optional<double> lambda_sigma;          // reported: fit, centre and spread in quadrature
  std::optional<double> lambda_sigma_fit;      // the joint covariance's, centre held exactly, times scatter_ratio
  // The pairs' own λ's about the pooled one, √(χ²/(k − 1)) over the k used pairs with a σ of
  // their own (the Birge ratio; with k ≥ 3). Above 1 the pairs disagree more than their σ's say
  // (a lens the one-parameter model misfits: a board near the edge prefers a stronger λ than
  // one at the centre; or a pair whose model does not hold): the covariance's σ is scaled by it.
  std::optional<double> scatter_ratio;
  std::optional<double> lambda_sigma_centre;   // λ's move when the centre moves by centre_sigma (x, y in quadrature)
  std::optional<double> lambda_sigma_spread;   // the halves' difference beyond their σ's
  std::optional<std::array<double, 2>> halves_lambda, halves_sigma;
  bool lambda_determined = false;
  std::string reason;  // when not determined
  int pairs_used = 0, correspondences = 0;
  double rms_px = 0.0;
  std::vector<PooledPairEstimate> pairs;
};

// `frame`: the views' size and distortion centre (all views of one camera).
PooledLambda estimate_pooled_lambda(const std::vector<PooledPairInput>& pairs, const ImageFrame& frame,
                                    const PooledLambdaOptions& options);

}  // namespace radmatch
