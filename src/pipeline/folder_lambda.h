// λ of a whole folder (a shoot or a video with one lens): the pair pipeline runs on pairs of
// neighbouring images, and the per-pair λ's are pooled by kernel voting (robust/kernel_peak.h),
// so that pairs that failed or fooled the estimator (no overlap, a moving subject) are outvoted.
// Pairs that do not determine λ abstain. When the neighbours give no consensus, pairs further
// apart are tried (i, i+2), then (i, i+3), ... within the pair budget. The consensus is the
// inverse-variance weighted mean of the pair λ's that agree with the peak.
// The pair estimator is passed in: `radmatch undistort --estimate` plugs the feature front end
// (radmatch pair) in here.
#pragma once

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/lambda_range.h"

namespace radmatch {

// λ (normalised units of the images) and its standard deviation from one pair.
struct PairLambda {
  double lambda = 0.0;
  double sigma = 0.0;
};
// λ estimated from two images, or nothing if the pair failed or abstained.
using PairLambdaEstimator =
    std::function<std::optional<PairLambda>(const std::string& image1, const std::string& image2)>;

struct FolderLambdaOptions {
  int max_pairs = 50;        // pairs tried in all: neighbours first, spread evenly over the sequence
  double bandwidth = 0.01;   // kernel width, normalised λ
  LambdaRange lambda_range;
  // A consensus needs at least this many pairs within three kernel widths of the peak, and at
  // least this share of the pairs that gave a λ: one pair alone, or among scattered others, is
  // no consensus (FolderLambda::agreed).
  int min_agreeing = 2;
  double min_agreeing_share = 0.5;
};

struct FolderLambda {
  double lambda = 0.0;  // weighted mean of the agreeing pairs' λ's (weights 1/σ²)
  // Its standard deviation: 1/√(Σ 1/σ²), scaled up by √(χ²/(k − 1)) when the k agreeing λ's
  // scatter more than their σ's say (the Birge ratio).
  double sigma = 0.0;
  double spread = 0.0;  // kernel-weighted standard deviation of the pair λ's about the peak
  int pairs_tried = 0, pairs_estimated = 0, pairs_agreeing = 0;
  int max_gap = 0;      // the furthest apart two images of a tried pair were in the sequence
  bool agreed = false;  // enough pairs agree (FolderLambdaOptions::min_agreeing, min_agreeing_share)
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::optional<PairLambda>> pair_lambdas;
};

// Pairs (i, i+gap) of a sequence of n images; at most max_pairs of them, evenly spaced.
std::vector<std::pair<int, int>> spaced_pairs(int n, int gap, int max_pairs);
inline std::vector<std::pair<int, int>> neighbour_pairs(int n, int max_pairs) { return spaced_pairs(n, 1, max_pairs); }
// How many pairs estimate_folder_lambda tries at most for n images (fewer when a consensus
// comes early): every pair, up to max_pairs.
inline int folder_pair_budget(int n, int max_pairs) {
  return static_cast<int>(std::min<long>(max_pairs, static_cast<long>(n) * (n - 1) / 2));
}

// The consensus λ of the pairs, or nothing when no pair gave a λ inside the range.
std::optional<FolderLambda> estimate_folder_lambda(const std::vector<std::string>& images,
                                                   const PairLambdaEstimator& estimate_pair,
                                                   const FolderLambdaOptions& options);

}  // namespace radmatch
