// Robust two-view estimation from correspondences in pixels: the layer under `radmatch
// estimate`, `pair` and `rank`. RANSAC (or kernel voting for λ, then RANSAC), LM refinement,
// re-evaluation of the inliers, the seed score, and the report.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/two_view_data.h"
#include "pipeline/two_view_estimate.h"
#include "solvers/registry.h"

namespace radmatch {

enum class ModelRequest { F, H, FH, Auto };

struct EstimateOptions {
  ModelRequest model = ModelRequest::Auto;
  std::optional<DistortionMode> distortion;  // default: shared for equal sizes, else separate
  std::string solver;                        // force a solver (for the family of its kind)
  double f_threshold_px = 2.0;               // Sampson-corrected distance through distortion
  double h_threshold_px = 3.0;               // RMS of the two transfer errors
  double confidence = 0.999;
  int max_iterations = 10000;
  uint64_t seed = 0;
  LambdaSelection lambda_selection = LambdaSelection::Ransac;
  int voting_samples = 1000;
  bool refine = true;
  double lambda_min = -2.0, lambda_max = 1.0;
  double seed_score_cutoff = 0.8;  // auto: H when H inliers / F inliers reaches this
  // With distortion estimated by RANSAC: keep λ only when it lowers the cost by more than the
  // BIC penalty for its extra parameters, else report the refined pinhole model (λ = 0).
  bool distortion_test = true;
  // Fewer correspondences than this: no estimation at all ("too few matches"), e.g. radmatch
  // rank's pairs that could not reach --min-inliers anyway.
  int min_correspondences = 0;
  // F's RANSAC stops early when no F with this many inliers is likely to exist
  // (RansacOptions::min_inliers_of_interest); 0: off.
  int f_min_inliers_of_interest = 0;
};

struct EstimateInput {
  ImageInfo image1, image2;              // sizes, centres, scales (paths for the report)
  std::vector<Eigen::Vector2d> x1, x2;   // pixels of the original images
};

DistortionMode default_distortion(const ImageInfo& a, const ImageInfo& b);
// The solver a family uses under these options; throws InputError for an unknown solver or
// one that does not fit the family.
const SolverInfo& choose_solver(ModelKind kind, DistortionMode mode, const EstimateOptions& options);

TwoViewEstimate estimate_two_view(const EstimateInput& input, const EstimateOptions& options);

// One family on a subset of the correspondences (all when `subset` is empty).
struct FamilyResult {
  bool found = false;
  std::string failure;
  TwoViewModel model;
  std::vector<int> inliers;  // indices into the full input
  int iterations = 0;
  double rms_initial = 0.0, rms_final = 0.0;
  int inliers_initial = 0;
  bool refined = false;
  std::string solver;
  std::optional<Eigen::Vector2d> voted_lambda;
  std::optional<DistortionTest> distortion_test;
};
FamilyResult estimate_family(const TwoViewData& data, const std::vector<int>& subset, ModelKind kind,
                             DistortionMode mode, const EstimateOptions& options);

}  // namespace radmatch
