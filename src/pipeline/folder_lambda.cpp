#include "pipeline/folder_lambda.h"

#include <algorithm>

#include "robust/kernel_peak.h"

namespace radmatch {

std::vector<std::pair<int, int>> neighbour_pairs(int n, int max_pairs) {
  std::vector<std::pair<int, int>> pairs;
  const int available = std::max(0, n - 1);
  const int count = std::min(available, std::max(0, max_pairs));
  for (int k = 0; k < count; ++k) {
    // Evenly spaced starts over [0, available): all neighbours when count == available.
    const int i = static_cast<int>(static_cast<long>(k) * available / count);
    pairs.emplace_back(i, i + 1);
  }
  return pairs;
}

std::optional<FolderLambda> estimate_folder_lambda(const std::vector<std::string>& images,
                                                   const PairLambdaEstimator& estimate_pair,
                                                   const FolderLambdaOptions& options) {
  FolderLambda out;
  out.pairs = neighbour_pairs(static_cast<int>(images.size()), options.max_pairs);
  std::vector<double> votes;
  for (const auto& [i, j] : out.pairs) {
    const std::optional<double> l = estimate_pair(images[i], images[j]);
    out.pair_lambdas.push_back(l);
    ++out.pairs_tried;
    if (!l) continue;
    ++out.pairs_estimated;
    votes.push_back(*l);
  }
  const auto peak = kernel_peak_1d(votes, options.bandwidth, options.lambda_range.min, options.lambda_range.max);
  if (!peak) return std::nullopt;
  out.lambda = peak->lambda.x();
  out.spread = peak->spread;
  out.pairs_agreeing = peak->votes;
  out.agreed = out.pairs_agreeing >= std::min(options.min_agreeing, out.pairs_estimated) &&
               out.pairs_agreeing >= options.min_agreeing_share * out.pairs_estimated;
  return out;
}

}  // namespace radmatch
