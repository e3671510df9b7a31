// The stages of one family's estimate (estimate_family in estimate_pipeline.h, run by
// estimate_family.cpp), one file each (docs/architecture.md): the search (family_search.cpp:
// the generators, kernel voting, RANSAC's options), the refinement (family_refinement.cpp: LM
// rounds and the influence limit), the distortion tests (distortion_test.cpp: separate against
// shared λ, distortion against pinhole). How sure λ is: lambda_checks.h. Internal to pipeline/.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/estimate_pipeline.h"
#include "robust/ransac.h"
#include "robust/two_view_estimator.h"

namespace radmatch {

// ---- The search (family_search.cpp).

// The estimator's settings from the options: kind, distortion, λ range, threshold, seed.
EstimatorSettings settings_for(ModelKind kind, DistortionMode mode, const EstimateOptions& o);

// A family's generators and settings: the estimator's settings (threshold, seed, λ range, the
// E family's focal lengths, the pinhole, non-minimal and inner solvers), the family's solver,
// the generator RANSAC draws with, and the name FamilyResult::solver reports.
struct FamilySearch {
  std::optional<Eigen::Vector2d> focal;  // the E family's, normalised
  const SolverInfo* solver = nullptr;    // choose_solver's
  const SolverInfo* sampler = nullptr;
  EstimatorSettings settings;
  std::string solver_name;
  // The sample RANSAC draws (5 or 6 for E).
  int sample_size() const { return focal ? (settings.six_point ? 6 : 5) : sampler->sample_size; }
};
// `all`: the whole data set (the E family's focal lengths are in its units).
FamilySearch family_search(const TwoViewData& all, ModelKind kind, DistortionMode mode, const EstimateOptions& o);

// EstimateOptions::lambda_selection voting, where it applies (a distortion model): λ fixed at
// the kernel-voting peak of the minimal solver's roots on `d`, drawn with the pinhole generator.
// False, with r->failure, when no root lies in the λ range.
bool vote_lambda(const TwoViewData& d, ModelKind kind, DistortionMode mode, const EstimateOptions& o,
                 FamilySearch& s, FamilyResult* r);

// DEGENSAC where it applies (see family_search.cpp).
void set_degeneracy_check(EstimatorSettings& s, const SolverInfo& sampler, const EstimateOptions& o);

// The search's RANSAC options; PROSAC's order of all the data (`order`, empty: uniform)
// restricted to `subset` (empty: all `all_size` correspondences).
RansacOptions family_ransac_options(ModelKind kind, const EstimateOptions& o, double threshold_px,
                                    const std::vector<int>& subset, const std::vector<int>& order, int all_size);

// ---- The refinement (family_refinement.cpp).

// What the stages after the search share: the family's data (a subset as its own data set),
// options, the search's estimator and settings.
struct FamilyContext {
  const TwoViewData& data;
  ModelKind kind;
  DistortionMode mode;
  const EstimateOptions& options;
  const std::optional<Eigen::Vector2d>& focal;
  const EstimatorSettings& settings;
  const TwoViewEstimator& est;
  const RansacOptions& ransac;
  int sample;  // the generator's sample size
};

// A refined model with its inliers and its MSAC cost over all correspondences.
struct Polished {
  Hypothesis h;
  std::vector<int> inliers;
  double cost;
  std::vector<int> influential;  // inliers left out of the fit (RefinementOptions::influence_limit_sigmas)
};

double rms_of(const TwoViewEstimator& est, const Hypothesis& h, const std::vector<int>& idx);

// Refine, re-evaluate the inliers, and once more on the new set if it changed (`rounds` in all),
// in `refine_mode`; then, for a distortion model, the influence limit. A step is kept only if it
// lowers the MSAC cost over all correspondences. `iterations`: LM's cap (0: the options').
Polished polish(const FamilyContext& c, const Hypothesis& from, const std::vector<int>& from_inliers,
                DistortionMode refine_mode, int rounds = 2, int iterations = 0);

// ---- The distortion tests (distortion_test.cpp).

// The refined pinhole model from a pinhole RANSAC, and whether it may be a chance fit
// (possible_chance_fit).
struct PinholeAlternative {
  Polished model;
  bool chance_fit = false;
  PinholeSearch search = PinholeSearch::Radmatch;  // which search found it
};
// The pinhole search (no more samples than `iterations`, the main search's), refined without
// λ; the distortion model refined from it replaces `polished` when its cost is lower. None when
// the pinhole search finds no model.
std::optional<PinholeAlternative> pinhole_alternative(const FamilyContext& c, int iterations, Polished& polished);

// Separate λ1, λ2 against one shared λ (r->separate_test): `polished` becomes the shared model
// when the second λ does not pay. The distortion mode kept; *separate_certainty the separate
// model's certainty while it is kept.
DistortionMode test_separate_against_shared(const FamilyContext& c, Polished& polished,
                                            std::optional<LambdaCertainty>* separate_certainty, FamilyResult* r);

// An H's λ its inliers fix, kSignificantLambda σ or more from 0 (the distortion test's guard is
// not for it).
bool significant_lambda(ModelKind kind, const LambdaCertainty& certainty, const TwoViewModel& model);

// The distortion model against the pinhole one (r->distortion_test): `polished` becomes the
// pinhole model when λ does not pay. `iterations`: the main search's.
void test_distortion_against_pinhole(const FamilyContext& c, const PinholeAlternative& pinhole, DistortionMode kept_mode,
                                     bool significant, int iterations, Polished& polished, FamilyResult* r);

}  // namespace radmatch
