// The peak of a Gaussian-kernel density of votes, in one or two dimensions: what kernel
// voting (robust/kernel_voting.h, Kukelova & Pajdla §4) and the folder consensus
// (pipeline/folder_lambda.h) take as the λ most votes agree on.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>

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

}  // namespace radmatch
