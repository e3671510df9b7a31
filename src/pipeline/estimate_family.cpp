// One family on a subset of the correspondences (estimate_family, estimate_pipeline.h): the
// stages of family_stages.h in order — the search, the refinement, the distortion tests, how
// sure λ is — with the checks that the data and the inliers can determine a model.
#include <cstdio>
#include <string>
#include <vector>

#include "pipeline/degenerate_points.h"
#include "pipeline/family_stages.h"
#include "pipeline/lambda_checks.h"
#include "pipeline/usac_pinhole.h"

namespace radmatch {
namespace {

// The refinement, the distortion tests and λ's certainty, from the search's best model and its
// inliers (both replaced by the result).
void refine_family(const FamilyContext& c, FamilyResult& r, bool fixed_lambda, Hypothesis& best,
                   std::vector<int>& inliers) {
  const EstimateOptions& o = c.options;
  const ModelKind kind = c.kind;
  const DistortionMode mode = c.mode;
  Polished polished = polish(c, best, inliers, mode);
  std::optional<PinholeAlternative> pinhole;  // the refined pinhole model, for the distortion test
  if (mode != DistortionMode::None && !fixed_lambda) pinhole = pinhole_alternative(c, r.iterations, polished);
  if (pinhole) r.pinhole_search = pinhole_search_name(pinhole->search);
  DistortionMode kept_mode = mode;
  // The separate model's certainty, also the result's when that model is kept.
  std::optional<LambdaCertainty> separate_certainty;
  if (mode == DistortionMode::Separate && o.distortion_test && !fixed_lambda)
    kept_mode = test_separate_against_shared(c, polished, &separate_certainty, &r);
  // How sure is λ? Its standard deviation at the distortion model's optimum. A λ the
  // inliers cannot fix (near-identity motion, a small radial range) is flagged as not
  // determined, whichever model the distortion test below then keeps: a pinhole model's
  // λ = 0 is then "cannot tell", not a measured zero, and a distortion model's λ is the best
  // fit for the geometry, not a measurement of the lens. (Replacing such a model by the
  // pinhole one cost ground-truth accuracy on distorted real pairs: booksh 12.0 → 27.7 px,
  // adam 2.5 → 17.9 px.)
  const double threshold = c.settings.threshold_px;
  r.lambda = separate_certainty
                 ? *separate_certainty
                 : lambda_certainty(polished.h.model, c.data, polished.inliers, kind, kept_mode, threshold, o);
  // A λ its inliers fix (σ within max_lambda_sigma) and that is kSignificantLambda σ or more
  // from 0, whatever the doubts below: the distortion test's guard is not for it.
  const bool significant = significant_lambda(kind, r.lambda, polished.h.model);
  if (r.lambda.determined)
    if (auto why = lambda_doubt(polished.h.model, c.data, polished.inliers, kind, kept_mode, threshold, c.sample,
                                r.iterations, o)) {
      r.lambda.determined = false;
      r.lambda.reason = *why;
    }
  if (pinhole && o.distortion_test)
    test_distortion_against_pinhole(c, *pinhole, kept_mode, significant, r.iterations, polished, &r);
  r.refined = polished.h.model.M != best.model.M || polished.h.model.lambda1 != best.model.lambda1;
  best = polished.h;
  r.influential = std::move(polished.influential);
  inliers = std::move(polished.inliers);
}

}  // namespace

FamilyResult estimate_family(const TwoViewData& all, const std::vector<int>& subset, ModelKind kind,
                             DistortionMode mode, const EstimateOptions& o, const std::vector<int>& order) {
  FamilyResult r;
  // Work on the subset as its own data set; map indices back at the end.
  TwoViewData data;
  const TwoViewData* d = &all;
  if (!subset.empty()) {
    data.s1 = all.s1;
    data.s2 = all.s2;
    for (int i : subset) {
      data.x1.push_back(all.x1[i]);
      data.x2.push_back(all.x2[i]);
    }
    d = &data;
  }
  FamilySearch search = family_search(all, kind, mode, o);
  r.solver = search.solver_name;
  const std::optional<Eigen::Vector2d>& focal = search.focal;
  EstimatorSettings& settings = search.settings;
  const std::string family_name = focal ? "E" : model_kind_name(kind);
  if (auto why = degenerate_points(*d, settings.threshold_px,
                                   "the " + std::to_string(d->size()) + " correspondences")) {
    r.failure = "no " + family_name + ": " + *why;
    return r;
  }
  if (!vote_lambda(*d, kind, mode, o, search, &r)) return r;
  r.solver = search.solver_name;

  const SolverInfo* sampler_solver = search.sampler;
  const int m = search.sample_size();
  if (d->size() < m) {
    r.failure = "needs at least " + std::to_string(m) + " correspondences for " +
                (focal ? std::string(r.solver) : std::string(sampler_solver->name)) + ", has " + std::to_string(d->size());
    return r;
  }
  set_degeneracy_check(settings, *sampler_solver, o);
  TwoViewEstimator est(*d, *sampler_solver, settings);
  const RansacOptions ro = family_ransac_options(kind, o, settings.threshold_px, subset, order, all.size());
  // A pinhole model's search (not the E family's, nor a λ fixed by voting): OpenCV's USAC
  // where EstimateOptions::pinhole_search says so.
  const bool usac = mode == DistortionMode::None && !focal && !settings.fixed_lambda &&
                    o.pinhole_search.of(kind, mode) == PinholeSearch::Usac;
  const auto result = usac ? usac_search(est, *d, kind, ro) : ransac(est, ro);
  if (mode == DistortionMode::None && !focal && !settings.fixed_lambda)
    r.pinhole_search = pinhole_search_name(usac ? PinholeSearch::Usac : PinholeSearch::Radmatch);
  r.iterations = result.iterations;
  r.found_at = result.found_at;
  r.completions = result.completions;
  r.completions_kept = result.completions_kept;
  // A model is found when it has more inliers than the points that determine one
  // (family_sample_sizes).
  const int determining = family_sample_sizes(kind, mode, o).determining;
  if (!result.found || static_cast<int>(result.inliers.size()) <= determining) {
    char at[32];
    std::snprintf(at, sizeof at, "%g", settings.threshold_px);  // 3 px, not std::to_string's 3.000000
    r.failure = "no " + family_name + " with more than " + std::to_string(determining) + " inliers at " + at + " px";
    return r;
  }
  if (auto why = degenerate_points(*d, result.inliers, settings.threshold_px,
                                   "its " + std::to_string(result.inliers.size()) + " inliers")) {
    r.failure = "no " + family_name + ": " + *why;
    return r;
  }
  Hypothesis best = result.model;
  std::vector<int> inliers = result.inliers;
  r.inliers_initial = static_cast<int>(inliers.size());
  r.rms_initial = rms_of(est, best, inliers);
  if (o.refinement.enabled) {
    const FamilyContext c{*d, kind, mode, o, focal, settings, est, ro, m};
    refine_family(c, r, settings.fixed_lambda.has_value(), best, inliers);
  }
  if (auto why = degenerate_points(*d, inliers, settings.threshold_px, "its " + std::to_string(inliers.size()) + " inliers")) {
    r.failure = "no " + family_name + ": " + *why;
    return r;
  }
  r.rms_final = rms_of(est, best, inliers);
  r.model = best.model;
  if (!subset.empty()) {
    for (int& i : inliers) i = subset[i];
    for (int& i : r.influential) i = subset[i];
  }
  r.inliers = std::move(inliers);
  r.found = true;
  return r;
}

}  // namespace radmatch
