#include "pipeline/estimate_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "io/errors.h"
#include "robust/kernel_voting.h"
#include "geometry/pixel_error.h"
#include "robust/ransac.h"
#include "robust/two_view_estimator.h"

namespace radmatch {
namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

EstimatorSettings settings_for(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  EstimatorSettings s;
  s.kind = kind;
  s.distortion = mode;
  s.lambda_range = o.lambda_range;
  s.threshold_px = o.threshold.of(kind);
  return s;
}

double rms_of(const TwoViewEstimator& est, const Hypothesis& h, const std::vector<int>& idx) {
  if (idx.empty()) return 0.0;
  double sum = 0.0;
  for (int i : idx) sum += est.residual2(h, i);
  return std::sqrt(sum / idx.size());
}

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

// The standard deviations of λ at a refined model (no step: the covariance at the model
// itself) and whether they are below EstimateOptions::max_lambda_sigma.
LambdaCertainty lambda_certainty(const TwoViewModel& model, const TwoViewData& d, const std::vector<int>& inliers,
                                 ModelKind kind, DistortionMode mode, double threshold_px, const EstimateOptions& o) {
  LambdaCertainty c;
  RefineOptions so = RefineOptions::for_family(kind, mode, threshold_px, o.lambda_range, 0);
  so.lambda_sigma = true;
  RefineSummary ss;
  refine_model(model, d, inliers, so, &ss);
  if (!ss.lambda_sigma) return c;
  const Eigen::Vector2d sl = *ss.lambda_sigma;
  c.sigma = sl;
  c.fitted = Eigen::Vector2d(model.lambda1, model.lambda2);
  const double worst = std::max(sl.x(), sl.y());
  if (!(worst <= o.max_lambda_sigma)) {
    char why[200];  // %g prints an infinite σ as "inf"
    std::snprintf(why, sizeof why,
                  "sigma(lambda) %.3g > %.3g: the inliers do not fix the distortion (too little motion, or too small "
                  "a range of radii)",
                  worst, o.max_lambda_sigma);
    c.determined = false;
    c.reason = why;
  }
  return c;
}

// Do the two halves of the inliers agree about λ? The covariance assumes the model is right;
// a model that fits the wrong geometry (an F across a moving object and its background, an H
// across two planes) bends λ differently in different parts of the image. Each split — left
// and right of the distortion centre in image 1, then above and below — refines the model on
// each half (each keeps the full range of radii) and compares the two λ's by the standard
// deviation of their difference, and by more than kHalvesTolerance: each half's refit is less
// well conditioned than the whole, and its covariance too optimistic (rendered general scenes
// at λ = −0.3, whole-scene λ within 0.002: halves up to 0.037 apart at 3.6σ; the real fisheye
// pairs with a wrong λ: halves 0.055 to 0.86 apart). A λ that cannot be cross-checked (fewer than min_half
// inliers on one side) is not determined either: its inliers cover too little of the image.
// Returns why the halves disagree or cannot be compared, if so.
// The largest fan among the inliers: the number of distinct points of one image matched to
// one point of the other (points compared on a 2-pixel grid). Many keypoints of a repetitive
// pattern can pass a ratio test onto one feature, and such a fan is a degenerate set that any
// F with its epipole there explains: a road camera's chessboard pair had 129 F "inliers", 103
// of them onto one point, and λ +0.12 ± 0.005 against a calibrated −0.087. (Tentative matches
// with several candidates per point make fans of 2 to 7, which are not; removing fans in the
// matcher instead cost accuracy on distorted real pairs.)
int largest_fan(const TwoViewData& d, const std::vector<int>& inliers) {
  using Cell = std::pair<long, long>;
  auto cell = [](const Eigen::Vector2d& x, double s) {
    return Cell(std::lround(std::floor(x.x() * s / 2.0)), std::lround(std::floor(x.y() * s / 2.0)));
  };
  int largest = 0;
  for (int side = 0; side < 2; ++side) {
    const auto& here = side == 0 ? d.x2 : d.x1;   // the shared point
    const auto& there = side == 0 ? d.x1 : d.x2;  // the points it is matched to
    const double s_here = side == 0 ? d.s2 : d.s1, s_there = side == 0 ? d.s1 : d.s2;
    std::map<Cell, std::set<Cell>> fans;
    for (int i : inliers) {
      std::set<Cell>& ends = fans[cell(here[i], s_here)];
      ends.insert(cell(there[i], s_there));
      largest = std::max(largest, static_cast<int>(ends.size()));
    }
  }
  return largest;
}

constexpr double kHalvesTolerance = 0.05;

std::optional<std::string> halves_disagree(const TwoViewModel& model, const TwoViewData& d,
                                           const std::vector<int>& inliers, ModelKind kind, DistortionMode mode,
                                           double threshold_px, const EstimateOptions& o, size_t min_half) {
  RefineOptions ro = RefineOptions::for_family(kind, mode, threshold_px, o.lambda_range, o.refinement.max_iterations);
  ro.lambda_sigma = true;
  const int components = mode == DistortionMode::Separate ? 2 : 1;
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<int> half[2];
    for (int i : inliers) half[d.x1[i][axis] < 0.0 ? 0 : 1].push_back(i);
    if (half[0].size() < min_half || half[1].size() < min_half) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "too few inliers on one side of the centre to cross-check lambda (%s %zu and %zu, needs %zu each)",
                    axis == 0 ? "left and right" : "above and below", half[0].size(), half[1].size(), min_half);
      return std::string(why);
    }
    Eigen::Vector2d lam[2], sd[2];
    bool ok = true;
    for (int h = 0; h < 2 && ok; ++h) {
      RefineSummary rs;
      const TwoViewModel m = refine_model(model, d, half[h], ro, &rs);
      ok = rs.usable && rs.lambda_sigma && rs.lambda_sigma->allFinite();
      if (ok) {
        lam[h] = Eigen::Vector2d(m.lambda1, m.lambda2);
        sd[h] = *rs.lambda_sigma;
      }
    }
    if (!ok) continue;
    for (int k = 0; k < components; ++k) {
      const double diff = std::abs(lam[0][k] - lam[1][k]), s = std::hypot(sd[0][k], sd[1][k]);
      if (!(diff > 3.0 * s && diff > kHalvesTolerance)) continue;
      char why[240];
      std::snprintf(why, sizeof why,
                    "the %s halves of the inliers disagree about lambda%d: %.3f +- %.3f against %.3f +- %.3f (%.1f "
                    "standard deviations): the model does not fit the whole scene",
                    axis == 0 ? "left and right" : "upper and lower", k + 1, lam[0][k], sd[0][k], lam[1][k], sd[1][k],
                    diff / s);
      return std::string(why);
    }
  }
  return std::nullopt;
}

// Reasons to doubt a λ whose σ is small: the covariance assumes the model and its inliers are
// right. Why λ is not a measurement, if it is not.
std::optional<std::string> lambda_doubt(const TwoViewModel& model, const TwoViewData& d, const std::vector<int>& inliers,
                                        ModelKind kind, DistortionMode mode, double threshold_px, int sample_size,
                                        int iterations, const EstimateOptions& o) {
  char why[240];
  // When RANSAC was unlikely ever to draw a clean sample, its model may be a chance fit of a
  // few points (an H with 16 of 148 inliers on the small chessboard of a road camera: λ = 0 ±
  // 0.013 against a calibrated −0.087).
  const int n = static_cast<int>(inliers.size());
  const double p_clean = clean_sample_probability(n, d.size(), sample_size, iterations);
  if (p_clean < 0.5) {
    std::snprintf(why, sizeof why,
                  "the model may be a chance fit: at %.1f%% inliers, %d samples of %d held an outlier-free one with "
                  "probability %.2f",
                  100.0 * n / d.size(), iterations, sample_size, p_clean);
    return std::string(why);
  }
  // F only: an H maps one point to one point.
  const int fan = kind == ModelKind::F ? largest_fan(d, inliers) : 0;
  if (fan > 0.2 * n) {
    std::snprintf(why, sizeof why,
                  "%d of the %d inliers are matches of one point to others (a fan: a degenerate set any F explains)",
                  fan, n);
    return std::string(why);
  }
  const size_t min_half = std::max<size_t>(15, 2 * static_cast<size_t>(sample_size));
  return halves_disagree(model, d, inliers, kind, mode, threshold_px, o, min_half);
}

// F and H measure the same lens. When their distortion models' λ's differ by more than three
// standard deviations of the difference (and by more than max_difference), one of them bought
// its λ with the wrong geometry. Which one may have depends on how much of F's inliers the
// plane holds (the seed score):
// - below kDominantPlane the H is a near-planar part of a 3D scene and its λ absorbs the
//   parallax (rendered general scenes at λ = −0.3, seed scores 0.29–0.37: H −0.12 … −0.43 with
//   σ ≈ 0.012, F −0.299 ± 0.004): H's λ is in doubt;
// - from there to the selection cutoff a plane dominates and F is fixed mostly by it and a few
//   other points, while the H may span two planes or motions: both are in doubt (a fisheye
//   pair at seed score 0.77: F +0.013 ± 0.003, H −0.337 ± 0.019, calibrated −0.394);
// - at or above the cutoff H explains the scene and F is degenerate: F's λ is in doubt, and
//   only a difference beyond kDegenerateFWander is evidence against H's (rendered planes at
//   λ = −0.3: F −0.326 ± 0.004, H −0.301 ± 0.002; fisheye pairs whose H spans two motions: F
//   −0.489 ± 0.011, H 0 ± 0.018, calibrated −0.394).
constexpr double kDegenerateFWander = 0.05;
constexpr double kDominantPlane = 0.5;

void check_lambda_agreement(ModelEstimate& f, ModelEstimate& h, double seed_score, double cutoff,
                            double max_difference) {
  const bool doubt_f = seed_score >= kDominantPlane;
  const LambdaCertainty &cf = f.lambda_certainty, &ch = h.lambda_certainty;
  if (!cf.sigma || !cf.fitted || !ch.sigma || !ch.fitted) return;
  for (int k = 0; k < 2; ++k) {
    const double diff = std::abs((*cf.fitted)[k] - (*ch.fitted)[k]);
    const double sd = std::hypot((*cf.sigma)[k], (*ch.sigma)[k]);
    if (!(diff > 3.0 * sd && diff > max_difference)) continue;
    char why[240];
    std::snprintf(why, sizeof why,
                  "F and H disagree about lambda%d: %.3f +- %.3f against %.3f +- %.3f (%.1f standard deviations)", k + 1,
                  (*cf.fitted)[k], (*cf.sigma)[k], (*ch.fitted)[k], (*ch.sigma)[k], diff / sd);
    const bool doubt_h = seed_score < cutoff || diff > kDegenerateFWander;
    for (ModelEstimate* m : {&h, &f})
      if (m->lambda_certainty.determined && (m == &h ? doubt_h : doubt_f)) {
        m->lambda_certainty.determined = false;
        m->lambda_certainty.reason = why;
      }
    return;
  }
}

ModelEstimate to_model_estimate(const FamilyResult& r, ModelKind kind, const EstimateOptions& o, const ImageInfo& a,
                                const ImageInfo& b) {
  ModelEstimate m;
  m.matrix = r.model.M;
  m.lambda1 = r.model.lambda1;
  m.lambda2 = r.model.lambda2;
  m.lambda_px1 = a.lambda_px(r.model.lambda1);
  m.lambda_px2 = b.lambda_px(r.model.lambda2);
  m.solver = r.solver;
  m.inliers = static_cast<int>(r.inliers.size());
  m.inlier_indices = r.inliers;
  m.rms_px = r.rms_final;
  if (r.refined) {
    m.rms_px_initial = r.rms_initial;
    m.inliers_initial = r.inliers_initial;
  }
  m.threshold_px = o.threshold.of(kind);
  m.iterations = r.iterations;
  m.distortion_test = r.distortion_test;
  m.separate_test = r.separate_test;
  m.voted_lambda = r.voted_lambda;
  m.lambda_certainty = r.lambda;
  return m;
}

}  // namespace

DistortionMode default_distortion(const ImageInfo& a, const ImageInfo& b) {
  return a.width == b.width && a.height == b.height ? DistortionMode::Shared : DistortionMode::Separate;
}

const SolverInfo& choose_solver(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  if (o.solver.empty()) return default_solver(kind, mode);
  const SolverInfo* s = find_solver(o.solver);
  if (!s) throw OptionError("solver", "unknown solver '" + o.solver + "'");
  if (s->kind != kind) return default_solver(kind, mode);  // the forced solver is for the other model
  if (s->distortion != mode)
    throw OptionError("solver", o.solver + " estimates " + distortion_mode_name(s->distortion) +
                                    " distortion, but the distortion asked for is " + distortion_mode_name(mode));
  return *s;
}

void EstimateOptions::check() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(threshold.f_px)) throw OptionError("f_threshold", "must be a positive number of pixels");
  if (!positive(threshold.h_px)) throw OptionError("h_threshold", "must be a positive number of pixels");
  if (!(ransac.confidence > 0.0 && ransac.confidence < 1.0))
    throw OptionError("confidence", "must be in (0, 1)");
  if (ransac.max_iterations < 1) throw OptionError("max_iterations", "must be at least 1");
  if (!lambda_range.valid()) throw OptionError("lambda_range", "must be MIN,MAX, finite, with MIN < MAX");
  if (voting_samples < 1) throw OptionError("voting_samples", "must be at least 1");
  if (!(seed_score_cutoff >= 0.0 && seed_score_cutoff <= 1.0))
    throw OptionError("seed_score_cutoff", "must be in [0, 1]");
  if (refinement.max_iterations < 1) throw OptionError("refinement_iterations", "must be at least 1");
  if (!(max_lambda_sigma > 0.0)) throw OptionError("max_lambda_sigma", "must be positive");
  if (!solver.empty()) {
    const SolverInfo* s = find_solver(solver);
    if (!s) throw OptionError("solver", "unknown solver '" + solver + "'");
    if (distortion) choose_solver(s->kind, *distortion, *this);
  }
}

FamilyResult estimate_family(const TwoViewData& all, const std::vector<int>& subset, ModelKind kind,
                             DistortionMode mode, const EstimateOptions& o) {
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
  const SolverInfo& solver = choose_solver(kind, mode, o);
  EstimatorSettings settings = settings_for(kind, mode, o);
  const SolverInfo* sampler_solver = &solver;
  r.solver = solver.name;
  if (mode != DistortionMode::None) settings.pinhole = &default_solver(kind, DistortionMode::None);
  if (kind == ModelKind::F) settings.non_minimal = find_solver(mode == DistortionMode::None ? "f8" : "f9l");

  if (o.lambda_selection == LambdaSelection::Voting && mode != DistortionMode::None) {
    KernelVotingOptions kv;
    kv.samples = o.voting_samples;
    kv.lambda_range = o.lambda_range;
    kv.seed = o.ransac.seed;
    const auto peak = kernel_vote_lambda(*d, solver, kv);
    if (!peak) {
      r.failure = std::string("kernel voting with ") + solver.name + " found no real root in the λ range";
      return r;
    }
    r.voted_lambda = peak->lambda;
    settings.fixed_lambda = std::array<double, 2>{peak->lambda.x(), peak->lambda.y()};
    sampler_solver = &default_solver(kind, DistortionMode::None);
    r.solver = std::string(solver.name) + "+voting+" + sampler_solver->name;
  }

  const int m = sampler_solver->sample_size;
  if (d->size() < m) {
    r.failure = "needs at least " + std::to_string(m) + " correspondences for " + sampler_solver->name + ", has " +
                std::to_string(d->size());
    return r;
  }
  TwoViewEstimator est(*d, *sampler_solver, settings);
  RansacOptions ro;
  ro.threshold = settings.threshold_px;
  ro.confidence = o.ransac.confidence;
  ro.max_iterations = o.ransac.max_iterations;
  ro.seed = o.ransac.seed;
  if (kind == ModelKind::F) ro.min_inliers_of_interest = o.ransac.f_min_inliers_of_interest;
  const auto result = ransac(est, ro);
  r.iterations = result.iterations;
  if (!result.found || static_cast<int>(result.inliers.size()) <= m) {
    r.failure = std::string("no ") + model_kind_name(kind) + " with more than " + std::to_string(m) +
                " inliers at " + std::to_string(settings.threshold_px) + " px";
    return r;
  }
  Hypothesis best = result.model;
  std::vector<int> inliers = result.inliers;
  r.inliers_initial = static_cast<int>(inliers.size());
  r.rms_initial = rms_of(est, best, inliers);

  if (o.refinement.enabled) {
    // Refine, re-evaluate the inliers, and once more on the new set if it changed. A result
    // is kept only if it lowers the MSAC cost over all correspondences, the criterion RANSAC
    // chose by: the refinement sees only the inliers and could trade some of them for λ.
    struct Polished {
      Hypothesis h;
      std::vector<int> inliers;
      double cost;
    };
    auto polish = [&](const Hypothesis& from, const std::vector<int>& from_inliers, DistortionMode refine_mode,
                      int rounds = 2, int iterations = 0) {
      const RefineOptions ropt = RefineOptions::for_family(kind, refine_mode, settings.threshold_px, o.lambda_range,
                                                           iterations > 0 ? iterations : o.refinement.max_iterations);
      Polished p{from, from_inliers, msac_cost(est, from, settings.threshold_px)};
      for (int round = 0; round < rounds; ++round) {
        RefineSummary summary;
        const TwoViewModel refined = refine_model(p.h.model, *d, p.inliers, ropt, &summary);
        if (!summary.usable || !est.plausible(refined)) break;
        const Hypothesis h = make_hypothesis(refined, kind);
        const double cost = msac_cost(est, h, settings.threshold_px);
        if (!(cost <= p.cost)) break;
        std::vector<int> new_inliers = inliers_of(est, h, settings.threshold_px);
        const bool same = new_inliers == p.inliers;
        p = Polished{h, std::move(new_inliers), cost};
        if (same) break;
      }
      return p;
    };
    Polished polished = polish(best, inliers, mode);
    std::optional<Polished> pinhole;  // the refined pinhole model, for the distortion test
    if (mode != DistortionMode::None && !settings.fixed_lambda) {
      // A pinhole RANSAC, refined without λ. It is also a second start, refined then with λ:
      // on nearly undistorted real pairs with a dominant plane, the distortion family's best
      // F can sit in a basin next to a wrong epipolar geometry that the pinhole search does
      // not see, and an H's λ can be bought by a few outliers.
      EstimatorSettings pin_settings = settings_for(kind, DistortionMode::None, o);
      if (kind == ModelKind::F) pin_settings.non_minimal = find_solver("f8");
      const SolverInfo& pin_solver = default_solver(kind, DistortionMode::None);
      TwoViewEstimator pin_est(*d, pin_solver, pin_settings);
      // No more samples than the main search drew: under strong distortion the pinhole model
      // finds few inliers and would otherwise run to the iteration cap for nothing.
      RansacOptions pin_ro = ro;
      pin_ro.max_iterations = std::max(1, r.iterations);
      const auto pin = ransac(pin_est, pin_ro);
      if (pin.found && static_cast<int>(pin.inliers.size()) > pin_solver.sample_size) {
        pinhole = polish(pin.model, pin.inliers, DistortionMode::None);
        // The distortion family contains the pinhole model (λ = 0): refined from the pinhole
        // optimum too, it can only improve on it (polish keeps a step only if the cost drops),
        // so the better of the two starts never ends above the pinhole's cost.
        const Polished p1 = polish(pinhole->h, pinhole->inliers, mode);
        if (p1.cost < polished.cost) polished = p1;
      }
    }
    // Separate λ1, λ2 must beat one shared λ by more than the extra parameter is worth (BIC, as
    // below): on repetitive texture or few inliers a second λ can buy mismatches. The shared
    // model is refined from the mean of the two.
    DistortionMode kept_mode = mode;
    if (mode == DistortionMode::Separate && o.distortion_test && !settings.fixed_lambda) {
      TwoViewModel mean = polished.h.model;
      mean.lambda1 = mean.lambda2 = 0.5 * (mean.lambda1 + mean.lambda2);
      // One short round on the separate model's inliers (a comparison of two fits to the same
      // points; the mean is close to the shared optimum): 10 LM iterations.
      const Polished shared = polish(make_hypothesis(mean, kind), polished.inliers, DistortionMode::Shared, 1, 10);
      r.separate_test = bic_test(shared.cost, polished.cost, 1, rms_of(est, polished.h, polished.inliers),
                                 polished.inliers.size());
      if (!r.separate_test->distortion_kept) {
        polished = shared;
        kept_mode = DistortionMode::Shared;
      }
    }
    // How sure is λ? Its standard deviation at the distortion model's optimum. A λ the
    // inliers cannot fix (near-identity motion, a small radial range) is flagged as not
    // determined, whichever model the distortion test below then keeps: a pinhole model's
    // λ = 0 is then "cannot tell", not a measured zero, and a distortion model's λ is the best
    // fit for the geometry, not a measurement of the lens. (Replacing such a model by the
    // pinhole one cost ground-truth accuracy on distorted real pairs: booksh 12.0 → 27.7 px,
    // adam 2.5 → 17.9 px.)
    r.lambda = lambda_certainty(polished.h.model, *d, polished.inliers, kind, kept_mode, settings.threshold_px, o);
    if (r.lambda.determined)
      if (auto why = lambda_doubt(polished.h.model, *d, polished.inliers, kind, kept_mode, settings.threshold_px, m,
                                  r.iterations, o)) {
        r.lambda.determined = false;
        r.lambda.reason = *why;
      }
    if (pinhole && o.distortion_test) {
      // The extra λ parameters must buy more than ln(n) σ̂² each.
      const DistortionTest t = bic_test(pinhole->cost, polished.cost, kept_mode == DistortionMode::Shared ? 1 : 2,
                                        rms_of(est, polished.h, polished.inliers), polished.inliers.size());
      if (!t.distortion_kept) polished = *pinhole;
      r.distortion_test = t;
    }
    r.refined = polished.h.model.M != best.model.M || polished.h.model.lambda1 != best.model.lambda1;
    best = polished.h;
    inliers = std::move(polished.inliers);
  }
  r.rms_final = rms_of(est, best, inliers);
  r.model = best.model;
  if (!subset.empty())
    for (int& i : inliers) i = subset[i];
  r.inliers = std::move(inliers);
  r.found = true;
  return r;
}

TwoViewEstimate estimate_two_view(const EstimateInput& in, const EstimateOptions& o) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  TwoViewEstimate out;
  TwoViewEstimate& rep = out;
  rep.images = {in.image1, in.image2};
  TwoViewData data;
  data.s1 = in.image1.scale;
  data.s2 = in.image2.scale;
  for (size_t i = 0; i < in.x1.size(); ++i) {
    data.x1.push_back((in.x1[i] - in.image1.center) / in.image1.scale);
    data.x2.push_back((in.x2[i] - in.image2.center) / in.image2.scale);
    rep.matches.push_back({in.x1[i], in.x2[i]});
  }
  const DistortionMode mode = o.distortion.value_or(default_distortion(in.image1, in.image2));
  rep.distortion = mode;
  rep.lambda_selection = o.lambda_selection;

  auto run = [&](ModelKind kind, const std::vector<int>& subset) {
    const auto t = std::chrono::steady_clock::now();
    FamilyResult r = estimate_family(data, subset, kind, mode, o);
    rep.timing_ms.emplace_back(std::string("estimate_") + model_kind_name(kind), elapsed_ms(t));
    if (r.found)
      rep.models[kind] = to_model_estimate(r, kind, o, in.image1, in.image2);
    else
      rep.failures[kind] = r.failure;
    return r;
  };

  if (static_cast<int>(data.size()) < o.min_correspondences) {
    out.failure = "too few matches: " + std::to_string(data.size()) + ", fewer than the " +
                  std::to_string(o.min_correspondences) + " asked for";
    rep.timing_ms.emplace_back("total", elapsed_ms(start));
    return out;
  }
  std::vector<std::string> failures;
  if (o.model == ModelRequest::F || o.model == ModelRequest::H) {
    const ModelKind kind = o.model == ModelRequest::F ? ModelKind::F : ModelKind::H;
    const FamilyResult r = run(kind, {});
    out.found = r.found;
    if (!r.found) out.failure = r.failure;
  } else {
    // Both (Kukelova et al. 2015 §5.2.2): F on all correspondences, then H among F's inliers.
    const FamilyResult f = run(ModelKind::F, {});
    const FamilyResult h = run(ModelKind::H, f.found ? f.inliers : std::vector<int>{});
    if (f.found && h.found) {
      rep.seed_score = static_cast<double>(h.inliers.size()) / f.inliers.size();
      check_lambda_agreement(rep.models.at(ModelKind::F), rep.models.at(ModelKind::H),
                             *rep.seed_score, o.seed_score_cutoff, o.max_lambda_sigma);
    }
    if (o.model == ModelRequest::FH) {
      out.found = f.found;
      if (!f.found) out.failure = f.failure;
    } else {
      char why[200];
      std::optional<ModelKind> selected;
      if (rep.seed_score && *rep.seed_score >= o.seed_score_cutoff) {
        selected = ModelKind::H;
        std::snprintf(why, sizeof why,
                      "seed score %.3f >= %.2f: the F inliers are explained by a homography (a plane or a "
                      "pure rotation), so F is not determined",
                      *rep.seed_score, o.seed_score_cutoff);
      } else if (rep.seed_score) {
        selected = ModelKind::F;
        std::snprintf(why, sizeof why, "seed score %.3f < %.2f: the scene has 3D structure", *rep.seed_score,
                      o.seed_score_cutoff);
      } else if (f.found) {
        selected = ModelKind::F;
        std::snprintf(why, sizeof why, "no homography among the F inliers");
      } else if (h.found) {
        selected = ModelKind::H;
        std::snprintf(why, sizeof why, "no F found; H on all correspondences");
      }
      if (selected) rep.selection = ModelSelection{*selected, why};
      out.found = rep.selection.has_value();
      if (!out.found) out.failure = f.failure + "; " + h.failure;
    }
  }
  rep.timing_ms.emplace_back("total", elapsed_ms(start));
  return out;
}

}  // namespace radmatch
