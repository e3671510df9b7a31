// λ selection by kernel voting (Kukelova & Pajdla §4, after Li & Hartley): the real roots of
// many random minimal samples are votes; their density, smoothed with a Gaussian kernel of
// fixed width, peaks at the λ (or (λ1, λ2)) most samples agree on. Outlier samples scatter
// their roots, inlier samples pile theirs up.
#pragma once

#include <cstdint>
#include <optional>

#include "geometry/lambda_range.h"
#include "geometry/two_view_data.h"
#include "robust/kernel_peak.h"
#include "solvers/registry.h"

namespace radmatch {

struct KernelVotingOptions {
  int samples = 1000;
  double bandwidth = 0.01;  // normalised λ units
  LambdaRange lambda_range;
  uint64_t seed = 0;
};

// Votes with the roots of `solver` (a shared or separate distortion solver) on random samples.
std::optional<KernelPeak> kernel_vote_lambda(const TwoViewData& data, const SolverInfo& solver,
                                             const KernelVotingOptions& options);

}  // namespace radmatch
