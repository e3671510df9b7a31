// OpenCV's USAC (cv::findFundamentalMat / cv::findHomography with MAGSAC++ scoring, Barath et
// al. 2020) as the robust search of a pinhole model (λ = 0): the distortion test's pinhole
// alternative and --distortion none, where EstimateOptions::pinhole_search chooses it.
// Internal to pipeline/ (OpenCV's calib3d comes with the features layer).
#pragma once

#include <optional>

#include "geometry/model_kind.h"
#include "geometry/two_view_data.h"
#include "geometry/two_view_model.h"
#include "robust/ransac.h"
#include "robust/two_view_estimator.h"

namespace radmatch {

// USAC_MAGSAC's pinhole F (7-point samples) or H (4-point samples) of `d`, in its normalised
// units, unit Frobenius norm, λ1 = λ2 = 0; none when OpenCV finds no model.
// OpenCV sees each image's points in pixels about its centre, s·x_n (a translation of the
// pixel coordinates, so that distances and `threshold_px` stay in pixels), and its matrix M_px
// is mapped back by x_px = S x_n, S = diag(s, s, 1): F_n = S2ᵀ F_px S1 (x2ᵀ F x1 = 0 for both),
// H_n = S2⁻¹ H_px S1. `seed`: USAC's random generator state.
std::optional<TwoViewModel> usac_pinhole_model(const TwoViewData& d, ModelKind kind, double threshold_px,
                                               double confidence, int max_iterations, uint64_t seed);

// The search's result as RANSAC's (robust/ransac.h) from usac_pinhole_model with ro's
// threshold, confidence, cap and seed: the inliers and MSAC cost by `est`'s residuals (the ones
// radmatch refines and compares with), and as `iterations` the samples the adaptive termination
// asks for at that inlier ratio, k = log(1 − confidence) / log(1 − wᵐ) within the cap, the
// count USAC stops at (possible_chance_fit reads it). found: a model with at least one inlier.
// (radmatch's final local optimisation from USAC's model, tried: bench_estimate_real with
// --distortion none, clean H BruggeTower 3.67 -> 4.77 px and twice the time for F; not kept.)
RansacResult<Hypothesis> usac_search(const TwoViewEstimator& est, const TwoViewData& d, ModelKind kind,
                                     const RansacOptions& ro);

}  // namespace radmatch
