// The search of one family (family_stages.h): which generators, kernel voting, RANSAC's options.
#include <array>
#include <string>
#include <vector>

#include "pipeline/family_stages.h"
#include "robust/kernel_voting.h"

namespace radmatch {

EstimatorSettings settings_for(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  EstimatorSettings s;
  s.kind = kind;
  s.distortion = mode;
  s.lambda_range = o.lambda_range;
  s.threshold_px = o.threshold.of(kind);
  s.seed = o.ransac.seed;
  return s;
}

FamilySearch family_search(const TwoViewData& all, ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  FamilySearch s;
  s.focal = essential_focal(o, all, kind);
  const std::optional<Eigen::Vector2d>& focal = s.focal;
  const SolverInfo& solver = choose_solver(kind, mode, o);
  s.solver = &solver;
  EstimatorSettings& settings = s.settings = settings_for(kind, mode, o);
  settings.focal = focal;
  settings.six_point = focal && o.essential_six_point();
  s.sampler = &solver;
  s.solver_name = settings.six_point ? kE6lSolver
                  : focal            ? (mode == DistortionMode::None ? "e5" : "e5_sampled_shared")
                                     : solver.name;
  // A sampled-λ generator has λ = 0 on its grid already.
  if (mode != DistortionMode::None && !solver.sampled_lambda && !focal)
    settings.pinhole = &default_solver(kind, DistortionMode::None);
  // The E family: hypotheses from e5 (TwoViewEstimator, EstimatorSettings::focal); F's
  // non-minimal and inner solvers would leave the essential matrices.
  if (kind == ModelKind::F && !focal) settings.non_minimal = find_solver(mode == DistortionMode::None ? "f8" : "f9l");
  // F's separate λ's trade against each other along a shallow valley, and the refinement of the
  // best sample's model can stop in a basin beside the truth: exact 10-point models of the LO
  // inliers are other starts (bench_estimate_synthetic, 30 seeds: 6 → 2 more than 0.02 off).
  if (kind == ModelKind::F && mode == DistortionMode::Separate && !focal) settings.inner = find_solver("f10l1l2");
  // For a shared λ, exact 9-point models of the final model's inliers, after the search only:
  // during it they would be starts in other basins as well, but the 9-point fits to inliers of
  // a dominant plane are plane fits that pre-empt DEGENSAC's completion (bench_degensac at
  // plane fraction 0.95: 19 → 13 of 30 seeds recovered). After it, they cost DEGENSAC
  // nothing and find what the search's basin missed: booksh's shared copy (bench_estimate_real)
  // 7.6 → 2.3 px, its λ 0 (the pinhole model kept) → −0.206 with the truth −0.2;
  // bench_estimate_synthetic F shared 0.0014 → 0.0012, the oracle's.
  if (kind == ModelKind::F && mode == DistortionMode::Shared && !focal) settings.final_inner = find_solver("f9l");
  return s;
}

bool vote_lambda(const TwoViewData& d, ModelKind kind, DistortionMode mode, const EstimateOptions& o,
                 FamilySearch& s, FamilyResult* r) {
  if (o.lambda_selection != LambdaSelection::Voting || mode == DistortionMode::None) return true;
  KernelVotingOptions kv;
  kv.samples = o.voting_samples;
  kv.lambda_range = o.lambda_range;
  kv.seed = o.ransac.seed;
  // Votes need exact λ's: a sampled-λ generator's are its grid's.
  const SolverInfo& voter = s.solver->sampled_lambda ? minimal_solver(kind, mode) : *s.solver;
  const auto peak = kernel_vote_lambda(d, voter, kv);
  if (!peak) {
    r->failure = std::string("kernel voting with ") + voter.name + " found no real root in the λ range";
    return false;
  }
  r->voted_lambda = peak->lambda;
  s.settings.fixed_lambda = std::array<double, 2>{peak->lambda.x(), peak->lambda.y()};
  s.sampler = &default_solver(kind, DistortionMode::None);
  s.solver_name = std::string(voter.name) + "+voting+" + (s.focal ? "e5" : s.sampler->name);
  return true;
}

// DEGENSAC where it applies: F from 7-point samples (not E's 5-point ones). The sample's test is at twice the H
// family's threshold: its H comes from three noisy points and F and transfers the sample's
// other points worse than a fitted H would (bench_degensac, 10 seeds: at 1× the test missed the
// plane on 2–4 seeds of 10 at plane fractions 0.8–0.95, at 2× on 1–2); a false alarm costs one
// completion, whose model is kept only if it lowers the cost. The completion's own plane test
// (on and off the plane) stays at the H threshold.
void set_degeneracy_check(EstimatorSettings& s, const SolverInfo& sampler, const EstimateOptions& o) {
  s.degeneracy_check = o.degeneracy_check && s.kind == ModelKind::F && !s.focal && sampler.sample_size == 7;
  s.degeneracy_threshold_px = 2.0 * o.threshold.h_px;
  s.plane_threshold_px = o.threshold.h_px;
}

RansacOptions family_ransac_options(ModelKind kind, const EstimateOptions& o, double threshold_px,
                                    const std::vector<int>& subset, const std::vector<int>& order, int all_size) {
  RansacOptions ro;
  ro.threshold = threshold_px;
  ro.confidence = o.ransac.confidence;
  ro.max_iterations = o.ransac.max_iterations;
  ro.seed = o.ransac.seed;
  ro.min_inliers_of_interest =
      kind == ModelKind::F ? o.ransac.f_min_inliers_of_interest : o.ransac.h_min_inliers_of_interest;
  // During the search, LO on each new best model goes on to a second and third step only while
  // each step grows the inliers by a tenth; three steps from the final model. Refinement is
  // nearly all of an estimate's time, and three steps on every new best spent most of it on
  // models soon replaced; one step left a sampled-λ model from a grid λ far from the lens's
  // (λ2 −0.4 against the grid's −0.3) at a partial inlier set that a second step would have
  // completed (a rendered scene: 120 inliers after one step from 84, 251 of 252 after two),
  // and the search then ran on for thousands of samples until a lucky one got there.
  // bench_estimate_synthetic, 30 seeds: F separate 65.7 → 35.5 ms, F shared, H unchanged.
  ro.max_local_steps = 3;
  ro.local_growth_to_continue = 0.1;
  ro.final_local_steps = 3;
  if (!order.empty()) {
    if (subset.empty()) {
      ro.quality_order = order;
    } else {
      // The subset's own indices, in the order of their data in the full one.
      std::vector<int> position(all_size, -1);
      for (int j = 0; j < static_cast<int>(subset.size()); ++j) position[subset[j]] = j;
      for (int i : order)
        if (position[i] >= 0) ro.quality_order.push_back(position[i]);
    }
  }
  return ro;
}

}  // namespace radmatch
