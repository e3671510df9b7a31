// How sure a model's λ is (pipeline/two_view_estimate.h: LambdaCertainty): its standard
// deviation from the refinement, and the reasons a small σ is still no measurement of the
// lens — a chance fit, a fan of matches, halves of the inliers that disagree, a shared λ over
// two different lenses, F and H that disagree. They set LambdaCertainty::determined and its
// reason, never the model.
#pragma once

#include <cmath>

#include <optional>
#include <string>
#include <vector>

#include "geometry/two_view_data.h"
#include "geometry/two_view_model.h"
#include "pipeline/estimate_pipeline.h"
#include "robust/ransac.h"

namespace radmatch {

// The standard deviations of λ at a refined model (the covariance at the model itself, no
// step, and the part of the distortion centre's uncertainty, EstimateOptions::center_sigma)
// and whether they are below EstimateOptions::max_lambda_sigma.
LambdaCertainty lambda_certainty(const TwoViewModel& model, const TwoViewData& data, const std::vector<int>& inliers,
                                 ModelKind kind, DistortionMode mode, double threshold_px, const EstimateOptions& options);

// |λ1 − λ2| of a separate-λ model in standard deviations of λ1 − λ2, from its lambda_certainty
// in separate mode; none when the inliers do not fix the difference.
std::optional<double> lambda_separation(const LambdaCertainty& separate);

// A model is a possible chance fit when RANSAC's samples held a clean one with a probability
// below this (clean_sample_probability, robust/ransac.h).
inline constexpr double kChanceFitBelow = 0.5;

// Whether a model with `inliers` of `data` correspondences, found by `iterations` samples of
// `sample_size`, is a possible chance fit (kChanceFitBelow).
inline bool possible_chance_fit(int inliers, int data, int sample_size, int iterations) {
  return clean_sample_probability(inliers, data, sample_size, iterations) < kChanceFitBelow;
}

// Two estimates of one λ disagree: their difference is beyond three standard deviations of it
// (σ_a, σ_b independent) and beyond `tolerance`, what the estimates' own conditioning can put
// between them (the rule of every comparison of two λ's: halves, F and H, one λ per image).
inline bool lambdas_disagree(double a, double sigma_a, double b, double sigma_b, double tolerance) {
  const double diff = std::abs(a - b);
  return diff > 3.0 * std::hypot(sigma_a, sigma_b) && diff > tolerance;
}

// Why a λ with a small σ is still not a measurement, if it is not: RANSAC's `iterations`
// samples of `sample_size` were unlikely to hold a clean one (kChanceFitBelow); (F) a fan of
// matches holds more than a fifth of the inliers; the two halves of the inliers disagree, or
// one is too small to compare; (shared λ) refitted with one λ per image, the two differ.
std::optional<std::string> lambda_doubt(const TwoViewModel& model, const TwoViewData& data,
                                        const std::vector<int>& inliers, ModelKind kind, DistortionMode mode,
                                        double threshold_px, int sample_size, int iterations,
                                        const EstimateOptions& options);

// Below this seed score (H inliers / F inliers) the H is a near-planar part of a 3D scene and
// only the H's λ can be in doubt; from it on, F's can be too (check_lambda_agreement).
inline constexpr double kDominantPlane = 0.5;

// F and H of one pair measure the same lens: when their λ's disagree, the λ's in doubt (by the
// seed score: see the .cpp) are marked not determined.
void check_lambda_agreement(ModelEstimate& f, ModelEstimate& h, double seed_score, double cutoff,
                            double max_difference);

// At or above the seed-score cutoff F (or E) is degenerate: its λ is marked not determined,
// with the reason naming the model `name` ("F" or "E").
void doubt_degenerate_f(ModelEstimate& f, double seed_score, double cutoff, const char* name);

}  // namespace radmatch
