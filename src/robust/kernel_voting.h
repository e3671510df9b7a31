// λ selection by kernel voting (Kukelova & Pajdla §4, after Li & Hartley): the real roots of
// many random minimal samples are votes; their density, smoothed with a Gaussian kernel of
// fixed width, peaks at the λ (or (λ1, λ2)) most samples agree on. Outlier samples scatter
// their roots, inlier samples pile theirs up.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "refine/refine.h"
#include "robust/model_family.h"

namespace radmatch {

struct KernelPeak {
  Eigen::Vector2d lambda = Eigen::Vector2d::Zero();  // (λ, λ) for one dimension
  double spread = 0.0;  // kernel-weighted standard deviation of the votes around the peak
  int votes = 0;        // votes within three kernel widths of the peak
};

// The highest peak of the Gaussian-kernel density of the votes in [lo, hi] (refined by mean
// shift from the best cell of a grid at a quarter of the bandwidth); nothing without votes.
std::optional<KernelPeak> kernel_peak_1d(std::span<const double> votes, double bandwidth, double lo, double hi);
std::optional<KernelPeak> kernel_peak_2d(std::span<const Eigen::Vector2d> votes, double bandwidth, double lo,
                                         double hi);

struct KernelVotingOptions {
  int samples = 1000;
  double bandwidth = 0.01;  // normalised λ units
  double lambda_min = -2.0, lambda_max = 1.0;
  uint64_t seed = 0;
};

// Votes with the roots of `solver` (a shared or separate distortion solver) on random samples.
std::optional<KernelPeak> kernel_vote_lambda(const TwoViewData& data, const SolverInfo& solver,
                                             const KernelVotingOptions& options);

}  // namespace radmatch
