// Sampled-λ hypothesis generators (Tzamos, Kocur, Ding, Sattler, Kukelova 2024, "Are minimal
// radial distortion solvers necessary for relative pose estimation?"): a pinhole solver on the
// sample undistorted at each λ of a fixed grid, the λ of the grid attached to its solutions.
// No solution carries the exact λ; RANSAC's local optimisation frees it (robust/
// two_view_estimator.h), and the smaller pinhole sample needs far fewer draws (7 points instead
// of 9 for F: 881 instead of 3,533 at 50 % outliers and 0.999 confidence).
//
// The grid is the paper's {0, −0.6, −1.2} for coordinates divided by max(W, H), that is
// {0, −0.15, −0.30} in radmatch's normalised units (x_n = (x − c)/s, s = max(W, H)/2): it
// spans the barrel distortion of phone, action-camera and wide-angle lenses, and λ = 0 makes the
// pinhole model a hypothesis of every draw. Shared λ tries the grid's values for both images;
// separate λ all 3 × 3 pairs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "geometry/model_kind.h"
#include "geometry/two_view_model.h"

namespace radmatch {

inline constexpr std::array<double, 3> kSampledLambdas = {0.0, -0.15, -0.30};

// The grid within a plausible range [lo, hi] (lo <= hi): each value clamped into it, repeats
// dropped, so that a range excluding some of the grid (a known lens, --lambda-range) still
// gets a hypothesis per draw at its λ's nearest to the grid's, instead of none.
struct LambdaGrid {
  std::array<double, kSampledLambdas.size()> values{};
  int size = 0;
  std::span<const double> span() const { return {values.data(), static_cast<size_t>(size)}; }
};
LambdaGrid sampled_lambda_grid(double lo, double hi);

// out[i] = x[i] / (1 + λ|x[i]|²) for the first out.size() points: the undistorted point
// (x, 1 + λ|x|²) ~ (p, 1) a pinhole solver sees; false where the division model is undefined
// (1 + λ|x|² ≤ 1e-6).
bool undistort_sample(std::span<const Eigen::Vector2d> x, double lambda, std::span<Eigen::Vector2d> out);

// Each appends every solution of the pinhole solver for every λ (pair) of the grid to *models
// after clearing it, and returns their number. Points where 1 + λ|x|² ≤ 0 make that λ give no
// solution. The sample sizes are the pinhole solvers': 7 for F (f7), 4 for H (h4).
int f7_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                      std::vector<TwoViewModel>* models);
int f7_sampled_separate(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        std::vector<TwoViewModel>* models);
int h4_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                      std::vector<TwoViewModel>* models);
int h4_sampled_separate(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        std::vector<TwoViewModel>* models);

// The same generators at the λ's of `grid` instead of kSampledLambdas: F (f7) or H (h4), one λ
// for both images or every pair of the grid's λ's.
int sampled_on_grid(ModelKind kind, bool separate, std::span<const double> grid, std::span<const Eigen::Vector2d> x1,
                    std::span<const Eigen::Vector2d> x2, std::vector<TwoViewModel>* models);

}  // namespace radmatch
