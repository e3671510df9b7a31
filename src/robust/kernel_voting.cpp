#include "robust/kernel_voting.h"

#include <cmath>
#include <vector>

#include "robust/sampler.h"

namespace radmatch {

std::optional<KernelPeak> kernel_vote_lambda(const TwoViewData& data, const SolverInfo& solver,
                                             const KernelVotingOptions& opt) {
  const int m = solver.sample_size;
  if (data.size() < m || solver.distortion == DistortionMode::None) return std::nullopt;
  UniformSampler sampler(data.size(), opt.seed);
  std::vector<int> sample(m);
  std::vector<Eigen::Vector2d> a(m), b(m);
  std::vector<TwoViewModel> solutions;
  std::vector<double> votes1;
  std::vector<Eigen::Vector2d> votes2;
  for (int s = 0; s < opt.samples; ++s) {
    sampler.sample(sample);
    for (int j = 0; j < m; ++j) {
      a[j] = data.x1[sample[j]];
      b[j] = data.x2[sample[j]];
    }
    solver.solve(a, b, &solutions);
    for (const auto& sol : solutions) {
      if (!std::isfinite(sol.lambda1) || !std::isfinite(sol.lambda2)) continue;
      if (solver.distortion == DistortionMode::Shared)
        votes1.push_back(sol.lambda1);
      else
        votes2.emplace_back(sol.lambda1, sol.lambda2);
    }
  }
  if (solver.distortion == DistortionMode::Shared)
    return kernel_peak_1d(votes1, opt.bandwidth, opt.lambda_range.min, opt.lambda_range.max);
  return kernel_peak_2d(votes2, opt.bandwidth, opt.lambda_range.min, opt.lambda_range.max);
}

}  // namespace radmatch
