#include "pipeline/folder_lambda.h"

#include <algorithm>
#include <cmath>

#include "robust/kernel_peak.h"

namespace radmatch {

std::vector<std::pair<int, int>> spaced_pairs(int n, int gap, int max_pairs) {
  std::vector<std::pair<int, int>> pairs;
  const int available = std::max(0, n - gap);
  const int count = std::min(available, std::max(0, max_pairs));
  for (int k = 0; k < count; ++k) {
    // Evenly spaced starts over [0, available): all of them when count == available.
    const int i = static_cast<int>(static_cast<long>(k) * available / count);
    pairs.emplace_back(i, i + gap);
  }
  return pairs;
}

namespace {

// The consensus of the votes so far (out.pair_lambdas): the kernel peak, then the weighted
// mean of the votes within three kernel widths of it.
bool pool(FolderLambda& out, const FolderLambdaOptions& options) {
  std::vector<double> votes;
  std::vector<PairLambda> given;
  for (const auto& l : out.pair_lambdas)
    if (l) {
      votes.push_back(l->lambda);
      given.push_back(*l);
    }
  out.pairs_estimated = static_cast<int>(votes.size());
  const auto peak = kernel_peak_1d(votes, options.bandwidth, options.lambda_range.min, options.lambda_range.max);
  if (!peak) return false;
  out.spread = peak->spread;
  double sw = 0.0, swl = 0.0;
  std::vector<const PairLambda*> agreeing;
  for (const PairLambda& l : given)
    if (std::abs(l.lambda - peak->lambda.x()) <= 3.0 * options.bandwidth) {
      const double w = 1.0 / std::max(l.sigma * l.sigma, 1e-12);
      sw += w;
      swl += w * l.lambda;
      agreeing.push_back(&l);
    }
  out.pairs_agreeing = static_cast<int>(agreeing.size());
  out.lambda = agreeing.empty() ? peak->lambda.x() : swl / sw;
  double chi2 = 0.0;
  for (const PairLambda* l : agreeing) chi2 += std::pow(l->lambda - out.lambda, 2) / std::max(l->sigma * l->sigma, 1e-12);
  const double birge = agreeing.size() > 1 ? std::sqrt(std::max(1.0, chi2 / (agreeing.size() - 1))) : 1.0;
  out.sigma = sw > 0.0 ? birge / std::sqrt(sw) : 0.0;
  out.agreed = out.pairs_agreeing >= options.min_agreeing &&
               out.pairs_agreeing >= options.min_agreeing_share * out.pairs_estimated;
  return true;
}

}  // namespace

std::optional<FolderLambda> estimate_folder_lambda(const std::vector<std::string>& images,
                                                   const PairLambdaEstimator& estimate_pair,
                                                   const FolderLambdaOptions& options) {
  FolderLambda out;
  const int n = static_cast<int>(images.size());
  bool pooled = false;
  // Neighbours first; while they give no consensus, pairs further apart, within the budget.
  for (int gap = 1; gap < n && out.pairs_tried < options.max_pairs && !(pooled && out.agreed); ++gap) {
    for (const auto& [i, j] : spaced_pairs(n, gap, options.max_pairs - out.pairs_tried)) {
      out.pairs.emplace_back(i, j);
      out.pair_lambdas.push_back(estimate_pair(images[i], images[j]));
      ++out.pairs_tried;
      out.max_gap = gap;
    }
    pooled = pool(out, options);
  }
  if (!pooled) return std::nullopt;
  return out;
}

}  // namespace radmatch
