// The RANSAC estimator for every two-view family (robust/ransac.h's interface): hypotheses
// from a minimal solver of the registry, residuals in distorted pixels
// (geometry/pixel_error.h), local optimisation by a short LM refinement on the inliers.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "refine/refine.h"
#include "solvers/registry.h"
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
  int inner_samples = 10;
  bool local_refinement = true;
  int lo_iterations = 8;
  int lo_max_points = 120;  // LO refines on at most this many inliers (evenly spread)
};

class TwoViewEstimator {
 public:
  using Model = Hypothesis;

  TwoViewEstimator(const TwoViewData& data, const SolverInfo& solver, const EstimatorSettings& settings)
      : data_(data), solver_(solver), settings_(settings) {}

  int sample_size() const { return solver_.sample_size; }
  int num_data() const { return data_.size(); }
  void generate(std::span<const int> sample, std::vector<Model>* models) const;
  double residual2(const Model& h, int i) const {  // inline: RANSAC's hot loop
    const TwoViewModel& m = h.model;
    if (settings_.kind == ModelKind::F)
      return f_distance2(m.M, m.lambda1, m.lambda2, data_.x1[i], data_.x2[i], data_.s1, data_.s2);
    return h_distance2(m.M, h.inverse, m.lambda1, m.lambda2, data_.x1[i], data_.x2[i], data_.s1, data_.s2);
  }
  void local_optimize(const Model& h, std::span<const int> inliers, std::vector<Model>* models) const;

  // Whether a model is finite and its λs are in the plausible range.
  bool plausible(const TwoViewModel& m) const;

 private:
  const TwoViewData& data_;
  const SolverInfo& solver_;
  EstimatorSettings settings_;
  mutable std::vector<TwoViewModel> solutions_, pinhole_solutions_;
  mutable std::vector<int> lo_points_;
  mutable std::vector<Eigen::Vector2d> lo_x1_, lo_x2_;
  mutable uint64_t inner_seed_ = 1;
};

}  // namespace radmatch
