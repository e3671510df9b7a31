// The refinement of one family's model (family_stages.h): LM rounds on the inliers, each kept
// only if it lowers the MSAC cost, and the influence limit.
#include <algorithm>
#include <cmath>
#include <vector>

#include "pipeline/family_stages.h"
#include "refine/refine.h"

namespace radmatch {
namespace {

// RefinementOptions::influence_limit_sigmas: at most one inlier in this many is left out.
constexpr int kInliersPerInfluential = 100;
// ... and one that moves λ by less than this is left in, whatever its σ's.
constexpr double kNegligibleLambda = 1e-4;

// RefinementOptions::influence_limit_sigmas. In-band outliers that fall where the
// epipolar geometry is most sensitive to λ can pull the separate λ's along the shallow valley
// between them: on rendered scenes (bench_estimate_synthetic, F separate) one such outlier
// among 250 inliers moved λ2 by 3σ, while no true inlier moved it by more than 0.62σ
// (leave-one-out, 30 scenes, 7,500 inliers). The fit leaves out the most influential inlier
// while one moves λ by more than the limit; the reported inliers leave it out too.
void drop_influential(const FamilyContext& c, Polished& p, const RefineOptions& ropt) {
  const double limit = c.options.refinement.influence_limit_sigmas;
  if (!(limit > 0.0)) return;
  std::vector<int> fit = p.inliers, dropped;
  const int most = static_cast<int>(fit.size()) / kInliersPerInfluential;
  TwoViewModel model = p.h.model;
  for (int k = 0; k < most; ++k) {
    RefineOptions io = ropt;
    io.max_iterations = 0;
    io.lambda_sigma = io.lambda_influence = true;
    RefineSummary s;
    refine_model(model, c.data, fit, io, &s);
    if (s.lambda_influence.empty() || !s.lambda_sigma || !s.lambda_sigma->allFinite()) break;
    // Each correspondence's move in standard deviations of λ; moves below kNegligibleLambda
    // are none (noise-free data: σ and the moves both vanish).
    const Eigen::Vector2d sigma = *s.lambda_sigma;
    int worst = -1;
    double worst_z = limit;
    for (size_t q = 0; q < fit.size(); ++q) {
      const Eigen::Vector2d move = s.lambda_influence[q].cwiseAbs();
      if (!(move.maxCoeff() > kNegligibleLambda)) continue;
      const double z = std::max(move.x() / sigma.x(), move.y() / sigma.y());
      if (z > worst_z) {
        worst_z = z;
        worst = static_cast<int>(q);
      }
    }
    if (worst < 0) break;
    dropped.push_back(fit[worst]);
    fit.erase(fit.begin() + worst);
    RefineSummary rs;
    const TwoViewModel refitted = refine_model(model, c.data, fit, ropt, &rs);
    if (!rs.usable || !c.est.plausible(refitted)) return;  // p unchanged
    model = refitted;
  }
  if (dropped.empty()) return;
  const Hypothesis h = make_hypothesis(model, c.kind);
  std::vector<int> kept = inliers_of(c.est, h, c.settings.threshold_px);
  std::sort(dropped.begin(), dropped.end());
  std::erase_if(kept, [&](int i) { return std::binary_search(dropped.begin(), dropped.end(), i); });
  p = Polished{h, std::move(kept), msac_cost(c.est, h, c.settings.threshold_px), std::move(dropped)};
}

}  // namespace

double rms_of(const TwoViewEstimator& est, const Hypothesis& h, const std::vector<int>& idx) {
  if (idx.empty()) return 0.0;
  double sum = 0.0;
  for (int i : idx) sum += est.residual2(h, i);
  return std::sqrt(sum / idx.size());
}

// The refinement sees only the inliers and could trade some of them for λ: a result is kept only
// if it lowers the MSAC cost over all correspondences, the criterion RANSAC chose by.
Polished polish(const FamilyContext& c, const Hypothesis& from, const std::vector<int>& from_inliers,
                DistortionMode refine_mode, int rounds, int iterations) {
  const double threshold = c.settings.threshold_px;
  RefineOptions ropt = RefineOptions::for_family(c.kind, refine_mode, threshold, c.options.lambda_range,
                                                 iterations > 0 ? iterations : c.options.refinement.max_iterations);
  ropt.focal = c.focal;
  Polished p{from, from_inliers, msac_cost(c.est, from, threshold), {}};
  for (int round = 0; round < rounds; ++round) {
    RefineSummary summary;
    const TwoViewModel refined = refine_model(p.h.model, c.data, p.inliers, ropt, &summary);
    if (!summary.usable || !c.est.plausible(refined)) break;
    const Hypothesis h = make_hypothesis(refined, c.kind);
    const double cost = msac_cost(c.est, h, threshold);
    if (!(cost <= p.cost)) break;
    std::vector<int> new_inliers = inliers_of(c.est, h, threshold);
    const bool same = new_inliers == p.inliers;
    p = Polished{h, std::move(new_inliers), cost, {}};
    if (same) break;
  }
  if (refine_mode != DistortionMode::None) drop_influential(c, p, ropt);
  return p;
}

}  // namespace radmatch
