// λ of a whole folder (a shoot or a video with one lens): the pair pipeline runs on pairs of
// neighbouring images, and the per-pair λ's are pooled by kernel voting (robust/kernel_peak.h),
// so that pairs that failed or fooled the estimator (no overlap, a moving subject) are outvoted.
// The pair estimator is passed in: `radmatch undistort --estimate` plugs the feature front end
// (radmatch pair) in here.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/lambda_range.h"

namespace radmatch {

// λ (normalised units of the images) estimated from two images, or nothing if the pair failed.
using PairLambdaEstimator = std::function<std::optional<double>(const std::string& image1, const std::string& image2)>;

struct FolderLambdaOptions {
  int max_pairs = 50;        // neighbouring pairs, spread evenly over the sequence
  double bandwidth = 0.01;   // kernel width, normalised λ
  LambdaRange lambda_range;
  // A consensus needs at least this many pairs within three kernel widths of the peak (or all
  // of them, when fewer gave a λ), and at least this share of the pairs that gave a λ: one
  // pair among scattered others is no consensus (FolderLambda::agreed).
  int min_agreeing = 2;
  double min_agreeing_share = 0.5;
};

struct FolderLambda {
  double lambda = 0.0;
  double spread = 0.0;  // kernel-weighted standard deviation of the pair λ's about the peak
  int pairs_tried = 0, pairs_estimated = 0, pairs_agreeing = 0;
  bool agreed = false;  // enough pairs agree (FolderLambdaOptions::min_agreeing, min_agreeing_share)
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::optional<double>> pair_lambdas;
};

// Pairs (i, i+1) of a sequence of n images; at most max_pairs of them, evenly spaced.
std::vector<std::pair<int, int>> neighbour_pairs(int n, int max_pairs);

// The consensus λ of the pairs, or nothing when no pair gave a λ inside the range.
std::optional<FolderLambda> estimate_folder_lambda(const std::vector<std::string>& images,
                                                   const PairLambdaEstimator& estimate_pair,
                                                   const FolderLambdaOptions& options);

}  // namespace radmatch
