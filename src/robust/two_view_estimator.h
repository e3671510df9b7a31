// The RANSAC estimator for every two-view family (robust/ransac.h's interface): hypotheses
// from a minimal solver of the registry, residuals in distorted pixels
// (geometry/pixel_error.h), local optimisation by a short LM refinement on the inliers.
#pragma once

#include <array>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "refine/refine.h"
#include "solvers/registry.h"
#include "solvers/sampled_lambda.h"
#include "geometry/pixel_error.h"

namespace radmatch {

// A hypothesis with what scoring needs precomputed (H⁻¹ for homographies).
struct Hypothesis {
  TwoViewModel model;
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
};
Hypothesis make_hypothesis(const TwoViewModel& model, ModelKind kind);

struct EstimatorSettings {
  ModelKind kind = ModelKind::F;
  DistortionMode distortion = DistortionMode::Shared;  // what LO refines
  LambdaRange lambda_range;                              // plausible λ
  double threshold_px = 2.0;
  // λ held fixed (kernel voting): sample points are undistorted with it and the solver (a
  // pinhole one) sees them as distortion-free.
  std::optional<std::array<double, 2>> fixed_lambda;
  // Also hypothesise λ = 0 from the pinhole solver on the first points of each sample: the
  // pinhole model is a member of every distortion family, and on nearly undistorted images
  // with few matches the distortion solver alone can settle on a λ that buys a few outliers.
  const SolverInfo* pinhole = nullptr;
  // A solver that takes any number of points (least squares): LO also starts a refinement
  // from its estimate on the LO inliers, a second, global start that escapes the basin of
  // the minimal sample's model when that one is off (Chum et al.'s inner non-minimal step).
  const SolverInfo* non_minimal = nullptr;
  // An exact solver drawn on random samples of the LO inliers (the inner RANSAC of Chum et
  // al.'s LO): its models are candidates too, starts in other basins than the refined one.
  const SolverInfo* inner = nullptr;
  // The same for the final model's LO only (local_optimize_final), in place of `inner` there.
  const SolverInfo* final_inner = nullptr;
  int inner_samples = 10;
  bool local_refinement = true;
  int lo_iterations = 8;
  int lo_max_points = 120;  // LO refines on at most this many inliers (evenly spread)
  // Hypotheses whose own sample violates the oriented epipolar constraint (F) or needs both
  // signs of H's depth factor (robust/oriented_constraints.h) are dropped before scoring.
  bool orientation_check = true;
  // DEGENSAC (robust/degeneracy.h), for F from 7-point samples only (f7 and the sampled-λ F
  // generators; other sample sizes are not covered and the flag does nothing): when a sample's
  // F is RANSAC's new best, the sample is tested for a dominant plane (≥ 5 of its 7 points on
  // one H compatible with F, at degeneracy_threshold_px of the H distance: twice the H
  // family's threshold in estimate_family), and if it is one, up to parallax_pairs pairs of
  // correspondences off that plane (H distance at least plane_threshold_px: the H threshold)
  // complete it by plane and parallax; the best such F is one more hypothesis
  // (complete_degenerate). Off: hypotheses and results as without it.
  bool degeneracy_check = false;
  double degeneracy_threshold_px = 6.0;
  double plane_threshold_px = 3.0;
  int parallax_pairs = 500;
  uint64_t seed = 0;  // of the parallax pairs' generator
  // The E family (kind F): the focal lengths (f1, f2) in normalised units. Hypotheses then come
  // from e5_sampled_shared (solvers/e5.h; e5 alone for DistortionMode::None or a fixed λ),
  // 5-point samples, the solver's own generator unused; each E is scored as the F it implies,
  // K2⁻ᵀ E K1⁻¹, and LO refines on the essential manifold (RefineOptions::focal).
  std::optional<Eigen::Vector2d> focal;
  // The E family with a free shared λ: hypotheses from the 6-point minimal solver e6l
  // (solvers/e6l.h) on 6-point samples instead.
  bool six_point = false;
};

class TwoViewEstimator {
 public:
  using Model = Hypothesis;

  TwoViewEstimator(const TwoViewData& data, const SolverInfo& solver, const EstimatorSettings& settings)
      : data_(data),
        solver_(solver),
        settings_(settings),
        grid_(sampled_lambda_grid(settings.lambda_range.min, settings.lambda_range.max)) {}

  int sample_size() const { return settings_.focal ? (e6l_hypotheses() ? 6 : 5) : solver_.sample_size; }
  int num_data() const { return data_.size(); }
  void generate(std::span<const int> sample, std::vector<Model>* models) const;
  double residual2(const Model& h, int i) const {  // inline: RANSAC's hot loop
    const TwoViewModel& m = h.model;
    if (settings_.kind == ModelKind::F)
      return f_distance2(m.M, m.lambda1, m.lambda2, data_.x1[i], data_.x2[i], data_.s1, data_.s2);
    return h_distance2(m.M, h.inverse, m.lambda1, m.lambda2, data_.x1[i], data_.x2[i], data_.s1, data_.s2);
  }
  // residual2 below t2, or some value ≥ t2 (robust/ransac.h): H skips the backward transfer of a
  // point whose forward one is already past the threshold.
  double residual2_below(const Model& h, int i, double t2) const {
    const TwoViewModel& m = h.model;
    if (settings_.kind == ModelKind::F) return residual2(h, i);
    return h_distance2_below(m.M, h.inverse, m.lambda1, m.lambda2, data_.x1[i], data_.x2[i], data_.s1, data_.s2, t2);
  }
  void local_optimize(const Model& h, std::span<const int> inliers, std::vector<Model>* models) const;
  void local_optimize_final(const Model& h, std::span<const int> inliers, std::vector<Model>* models) const;
  // RANSAC's hook for a new best model h from `sample` (robust/ransac.h): with
  // degeneracy_check, h's F from an H-degenerate 7-point sample completed by plane and parallax
  // (at most one model); nothing otherwise.
  void complete_degenerate(std::span<const int> sample, const Model& h, std::vector<Model>* models) const;

  // Whether a model is finite and its λs are in the plausible range.
  bool plausible(const TwoViewModel& m) const;

 private:
  // local_optimize with `inner` as the exact solver of the inner samples (none: nullptr).
  void local_optimize_with(const Model& h, std::span<const int> inliers, const SolverInfo* inner,
                           std::vector<Model>* models) const;
  bool e6l_hypotheses() const {
    return settings_.six_point && !settings_.fixed_lambda && settings_.distortion == DistortionMode::Shared;
  }
  const TwoViewData& data_;
  const SolverInfo& solver_;
  EstimatorSettings settings_;
  LambdaGrid grid_;  // the sampled-λ generators' grid within the plausible range
  mutable std::vector<TwoViewModel> solutions_, pinhole_solutions_;
  mutable std::vector<int> lo_points_;
  mutable std::vector<Eigen::Vector2d> lo_x1_, lo_x2_;
  mutable uint64_t inner_seed_ = 1;
  mutable std::mt19937_64 parallax_rng_{settings_.seed ^ 0xd1b54a32d192ed03ull};
  mutable std::vector<int> parallax_points_;
};

}  // namespace radmatch
