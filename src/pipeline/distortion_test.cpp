// The distortion tests of one family's refined model (family_stages.h): separate λ's against
// one shared λ, and the distortion model against the pinhole one, by BIC with the guards that
// protect a sound pinhole model.
#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/family_stages.h"
#include "pipeline/lambda_checks.h"
#include "pipeline/usac_pinhole.h"

namespace radmatch {
namespace {

// Two λ's this many standard deviations of their difference apart (lambda_separation) are
// worth their parameter without refitting the shared model: in 77 separate tests
// (bench_estimate_synthetic's H and F at λ −0.2 / −0.4, bench_estimate_real's separate copies)
// every pair from 4.7σ on kept separate λ's, and from 20σ on the shared refit's cost was above
// the separate one's by at least 36 BIC penalties. That refit, 10 LM iterations from far
// off, was 18 % of an H estimate's time at −0.2 / −0.4.
constexpr double kClearlySeparate = 20.0;

// The share of the pinhole model's cost that a λ the data do not determine must buy to be kept.
constexpr double kUndeterminedLambdaGain = 0.1;
// A λ this many of its standard deviations from 0 is no fitted noise (the distortion test).
constexpr double kSignificantLambda = 3.0;

// BIC (Schwarz): a richer model with `extra` more parameters is worth it when its MSAC cost is
// below the simpler model's by more than extra × σ̂² × ln(n), σ̂ its RMS inlier error.
DistortionTest bic_test(double simpler_cost, double richer_cost, int extra, double rms, size_t inliers) {
  DistortionTest t;
  t.pinhole_cost = simpler_cost;
  t.distortion_cost = richer_cost;
  t.penalty = extra * std::max(rms * rms, 1e-6) * std::log(std::max<double>(2.0, static_cast<double>(inliers)));
  t.distortion_kept = simpler_cost - richer_cost > t.penalty;
  return t;
}

}  // namespace

std::optional<PinholeAlternative> pinhole_alternative(const FamilyContext& c, int iterations, Polished& polished) {
  // A pinhole RANSAC, refined without λ. It is also a second start, refined then with λ:
  // on nearly undistorted real pairs with a dominant plane, the distortion family's best
  // F can sit in a basin next to a wrong epipolar geometry that the pinhole search does
  // not see, and an H's λ can be bought by a few outliers.
  const EstimateOptions& o = c.options;
  EstimatorSettings pin_settings = settings_for(c.kind, DistortionMode::None, o);
  pin_settings.focal = c.focal;
  if (c.kind == ModelKind::F && !c.focal) pin_settings.non_minimal = find_solver("f8");
  const SolverInfo& pin_solver = default_solver(c.kind, DistortionMode::None);
  set_degeneracy_check(pin_settings, pin_solver, o);
  TwoViewEstimator pin_est(c.data, pin_solver, pin_settings);
  // No more samples than the main search drew: under strong distortion the pinhole model
  // finds few inliers and would otherwise run to the iteration cap for nothing.
  RansacOptions pin_ro = c.ransac;
  pin_ro.max_iterations = std::max(1, iterations);
  const PinholeSearch search = c.focal ? PinholeSearch::Radmatch : o.pinhole_search.of(c.kind, c.mode);
  const auto pin = search == PinholeSearch::Usac ? usac_search(pin_est, c.data, c.kind, pin_ro) : ransac(pin_est, pin_ro);
  if (!pin.found || static_cast<int>(pin.inliers.size()) <= pin_est.sample_size()) return std::nullopt;
  PinholeAlternative a;
  a.search = search;
  a.model = polish(c, pin.model, pin.inliers, DistortionMode::None);
  a.chance_fit =
      possible_chance_fit(static_cast<int>(a.model.inliers.size()), c.data.size(), pin_est.sample_size(), pin.iterations);
  // The distortion family contains the pinhole model (λ = 0): refined from the pinhole
  // optimum too, it can only improve on it (polish keeps a step only if the cost drops),
  // so the better of the two starts never ends above the pinhole's cost.
  const Polished p1 = polish(c, a.model.h, a.model.inliers, c.mode);
  if (p1.cost < polished.cost) polished = p1;
  return a;
}

// Separate λ1, λ2 must beat one shared λ by more than the extra parameter is worth (BIC, as
// below): on repetitive texture or few inliers a second λ can buy mismatches. The shared
// model is refined from the mean of the two, unless they are kClearlySeparate standard
// deviations of their difference apart.
DistortionMode test_separate_against_shared(const FamilyContext& c, Polished& polished,
                                            std::optional<LambdaCertainty>* separate_certainty, FamilyResult* r) {
  const double threshold = c.settings.threshold_px;
  *separate_certainty = lambda_certainty(polished.h.model, c.data, polished.inliers, c.kind, c.mode, threshold, c.options);
  const std::optional<double> z = lambda_separation(**separate_certainty);
  const double rms = rms_of(c.est, polished.h, polished.inliers);
  DistortionMode kept_mode = c.mode;
  if (z && *z >= kClearlySeparate) {
    r->separate_test = bic_test(std::numeric_limits<double>::quiet_NaN(), polished.cost, 1, rms, polished.inliers.size());
    r->separate_test->distortion_kept = true;
  } else {
    TwoViewModel mean = polished.h.model;
    mean.lambda1 = mean.lambda2 = 0.5 * (mean.lambda1 + mean.lambda2);
    // One short round on the separate model's inliers (a comparison of two fits to the same
    // points; the mean is close to the shared optimum): 10 LM iterations.
    const Polished shared = polish(c, make_hypothesis(mean, c.kind), polished.inliers, DistortionMode::Shared, 1, 10);
    r->separate_test = bic_test(shared.cost, polished.cost, 1, rms, polished.inliers.size());
    if (!r->separate_test->distortion_kept) {
      polished = shared;
      kept_mode = DistortionMode::Shared;
      separate_certainty->reset();
    }
  }
  r->separate_test->lambda_difference_sigmas = z;
  return kept_mode;
}

bool significant_lambda(ModelKind kind, const LambdaCertainty& certainty, const TwoViewModel& model) {
  return kind == ModelKind::H && certainty.determined && certainty.sigma &&
         (std::abs(model.lambda1) >= kSignificantLambda * certainty.sigma->x() ||
          std::abs(model.lambda2) >= kSignificantLambda * certainty.sigma->y());
}

void test_distortion_against_pinhole(const FamilyContext& c, const PinholeAlternative& pinhole, DistortionMode kept_mode,
                                     bool significant, int iterations, Polished& polished, FamilyResult* r) {
  // The extra λ parameters must buy more than ln(n) σ̂² each; a λ that is not determined
  // also at least kUndeterminedLambdaGain of the pinhole cost: otherwise it is fitted noise
  // or a few outliers it bought (clean booksh, 41 matches: λ +0.16 kept by BIC alone, 4.7 px
  // from the ground truth against the pinhole model's 1.3 px; bench_estimate_real: clean
  // pairs no worse than USAC 8 → 9 of 11).
  DistortionTest t = bic_test(pinhole.model.cost, polished.cost, kept_mode == DistortionMode::Shared ? 1 : 2,
                              rms_of(c.est, polished.h, polished.inliers), polished.inliers.size());
  // Not for an H's λ with a small σ, kSignificantLambda σ or more from 0, that a cross-check
  // doubts (one-sided inliers, disagreeing halves): the data fix that λ for this model, it
  // is only no measurement of the lens, and it stays "not determined". The guard had kept
  // the pinhole model on BruggeTower's shared copy, 37 px from the ground truth (`pair`,
  // SIFT matches; with its λ 1.4 px, 3.0 after guided re-matching), and on clean WhiteBoard
  // (bench_estimate_real 1.27 → 1.16 px). An F is left to the guard: near a dominant plane
  // it bends along the plane's ambiguity, and BIC alone let it buy matches at rank's 10 px
  // (WhiteBoard's separate copy: seed score 0.92 → 0.79, the clean pair's 0.90). Nor for
  // λ's nearer 0: on undistorted synthetic scenes with 40 matches, a third wrong, BIC alone
  // kept λ's of 1.6–2.5 σ, up to 0.014, on 5 of 24.
  // Nor where either model may be a chance fit: the guard protects a sound pinhole model,
  // and there is none. On two of the real pairs' distorted copies (SIFT matches) it had kept
  // chance-fit pinhole models with 7 and 72 inliers, 793 and 189 px from the ground truth,
  // against distortion models with 18 and 108.
  // (A guard of a tenth of the pinhole inliers' t² instead, scaled by what the pinhole model
  // explains rather than by its outliers, lost adam's shared copy: 20 matches, λ −0.3 gave
  // way to the pinhole model, 1.52 → 2.57 px.)
  const bool chance_fit = pinhole.chance_fit || possible_chance_fit(static_cast<int>(polished.inliers.size()),
                                                                    c.data.size(), c.sample, iterations);
  if (!r->lambda.determined && !significant && !chance_fit) {
    t.penalty = std::max(t.penalty, kUndeterminedLambdaGain * t.pinhole_cost);
    t.distortion_kept = t.pinhole_cost - t.distortion_cost > t.penalty;
  }
  if (!t.distortion_kept) polished = pinhole.model;
  r->distortion_test = t;
}

}  // namespace radmatch
