#include "pipeline/estimate_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "io/errors.h"
#include "pipeline/degenerate_points.h"
#include "pipeline/lambda_checks.h"
#include "robust/kernel_voting.h"
#include "geometry/matrix3.h"
#include "geometry/pixel_error.h"
#include "robust/ransac.h"
#include "robust/two_view_estimator.h"
#include "solvers/relative_pose.h"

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
  s.seed = o.ransac.seed;
  return s;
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

// RefinementOptions::influence_limit_sigmas: at most one inlier in this many is left out.
constexpr int kInliersPerInfluential = 100;
// ... and one that moves λ by less than this is left in, whatever its σ's.
constexpr double kNegligibleLambda = 1e-4;

double rms_of(const TwoViewEstimator& est, const Hypothesis& h, const std::vector<int>& idx) {
  if (idx.empty()) return 0.0;
  double sum = 0.0;
  for (int i : idx) sum += est.residual2(h, i);
  return std::sqrt(sum / idx.size());
}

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
  m.influential_indices = r.influential;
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

// The E family's E, R, t from the refined F of the lifted points: E = K2ᵀ F K1, the pose the
// cheirality of the inliers picks (solvers/relative_pose.h), E reported as [t]×R.
EssentialEstimate essential_of(const FamilyResult& r, const TwoViewData& d, const Eigen::Vector2d& focal,
                               const EstimateOptions& o) {
  EssentialEstimate e;
  e.focal_px = Eigen::Vector2d(*o.focal1_px, *o.focal2_px);
  const Eigen::Matrix3d E = essential_from_fundamental(r.model.M, focal.x(), focal.y());
  std::vector<Eigen::Vector3d> rays1, rays2;
  for (int i : r.inliers) {
    const Eigen::Vector2d &a = d.x1[i], &b = d.x2[i];
    rays1.emplace_back(a.x() / focal.x(), a.y() / focal.x(), 1.0 + r.model.lambda1 * a.squaredNorm());
    rays2.emplace_back(b.x() / focal.y(), b.y() / focal.y(), 1.0 + r.model.lambda2 * b.squaredNorm());
  }
  RelativePose pose;
  e.in_front = pose_from_essential(E, rays1, rays2, &pose);
  e.R = pose.R;
  e.t = pose.t;
  e.E = skew(e.t) * e.R;
  if (e.E.norm() > 0) e.E /= e.E.norm();
  e.rotation_deg = std::acos(std::clamp(0.5 * (e.R.trace() - 1.0), -1.0, 1.0)) * 180.0 / M_PI;
  e.baseline = -(e.R.transpose() * e.t);
  if (e.baseline.norm() > 0) e.baseline.normalize();
  e.azimuth_deg = std::atan2(e.baseline.x(), e.baseline.z()) * 180.0 / M_PI;
  e.elevation_deg = std::asin(std::clamp(-e.baseline.y(), -1.0, 1.0)) * 180.0 / M_PI;
  return e;
}

// The F family's λ (F or E) against the H found among its inliers (lambda_checks.h): the two
// must agree, and at or above the seed-score cutoff F is degenerate.
void cross_check_with_h(TwoViewEstimate& rep, ModelEstimate& h, double seed_score, const EstimateOptions& o) {
  ModelEstimate& f = rep.models.at(ModelKind::F);
  check_lambda_agreement(f, h, seed_score, o.seed_score_cutoff, o.max_lambda_sigma);
  doubt_degenerate_f(f, seed_score, o.seed_score_cutoff, rep.kind_name(ModelKind::F));
}

}  // namespace

DistortionMode default_distortion(const ImageInfo& a, const ImageInfo& b) {
  return a.width == b.width && a.height == b.height ? DistortionMode::Shared : DistortionMode::Separate;
}

const SolverInfo& choose_solver(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  if (o.solver.empty()) return default_solver(kind, mode);
  if (o.solver == kE6lSolver) {
    if (!o.essential())
      throw OptionError("solver", "e6l estimates E and λ of calibrated cameras: it needs the focal lengths");
    if (mode != DistortionMode::Shared)
      throw OptionError("solver", std::string("e6l estimates one shared λ, but the distortion asked for is ") +
                                      distortion_mode_name(mode));
    return default_solver(kind, mode);  // E's hypotheses come from e6l itself (EstimatorSettings::six_point)
  }
  const SolverInfo* s = find_solver(o.solver);
  if (!s) throw OptionError("solver", "unknown solver '" + o.solver + "'");
  if (s->kind != kind) return default_solver(kind, mode);  // the forced solver is for the other model
  if (s->distortion != mode)
    throw OptionError("solver", o.solver + " estimates " + distortion_mode_name(s->distortion) +
                                    " distortion, but the distortion asked for is " + distortion_mode_name(mode));
  return *s;
}

FamilySampleSizes family_sample_sizes(ModelKind kind, DistortionMode mode, const EstimateOptions& o) {
  const bool focal = kind == ModelKind::F && o.essential();
  const SolverInfo& solver = choose_solver(kind, mode, o);
  FamilySampleSizes z;
  z.solver = o.essential_six_point() && focal ? kE6lSolver
             : focal                          ? (mode == DistortionMode::None ? "e5" : "e5_sampled_shared")
                                              : solver.name;
  const bool voting = o.lambda_selection == LambdaSelection::Voting && mode != DistortionMode::None;
  const SolverInfo& sampler = voting ? default_solver(kind, DistortionMode::None) : solver;
  z.sample = focal ? (o.essential_six_point() ? 6 : 5) : sampler.sample_size;
  z.determining = voting  ? z.sample
                  : focal ? 6
                          : std::max(z.sample, minimal_solver(kind, mode).sample_size);
  z.needed = z.determining + 1;
  if (voting) {
    const SolverInfo& voter = solver.sampled_lambda ? minimal_solver(kind, mode) : solver;
    z.needed = std::max(z.needed, voter.sample_size);
    if (!focal) z.solver = voter.name;
  }
  return z;
}

void require_minimal_sample(const EstimateInput& in, const EstimateOptions& o, const std::string& source) {
  const DistortionMode mode = o.distortion.value_or(default_distortion(in.image1, in.image2));
  std::optional<FamilySampleSizes> need;
  std::string family;
  auto consider = [&](ModelKind kind) {
    const FamilySampleSizes z = family_sample_sizes(kind, mode, o);
    if (!need || z.needed > need->needed) {
      need = z;
      family = kind == ModelKind::F && o.essential() ? "E" : model_kind_name(kind);
    }
  };
  if (o.model != ModelRequest::H) consider(ModelKind::F);
  if (o.model != ModelRequest::F && o.model != ModelRequest::E) consider(ModelKind::H);
  const int n = static_cast<int>(in.x1.size());
  if (need && n < need->needed)
    throw InputError(source + ": " + std::to_string(n) + " correspondences, fewer than the " +
                     std::to_string(need->needed) + " that " + family + " with solver " + need->solver +
                     " needs (a model needs more inliers than the " + std::to_string(need->determining) +
                     " points that determine it)");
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
  if (!(center_sigma >= 0.0 && std::isfinite(center_sigma)))
    throw OptionError("center_sigma", "must be finite and not negative");
  if (focal1_px && !positive(*focal1_px)) throw OptionError("focal1", "must be a positive number of pixels");
  if (focal2_px && !positive(*focal2_px)) throw OptionError("focal2", "must be a positive number of pixels");
  if (focal1_px.has_value() != focal2_px.has_value())
    throw OptionError(focal1_px ? "focal2" : "focal1", "the focal lengths of both images are needed");
  if (model == ModelRequest::E && !focal1_px)
    throw OptionError("model", "E needs the focal lengths of the cameras (--focal, or --focal1 and --focal2)");
  if (solver == kE6lSolver) {
    choose_solver(ModelKind::F, distortion.value_or(DistortionMode::Shared), *this);  // focal lengths, shared λ
  } else if (!solver.empty()) {
    const SolverInfo* s = find_solver(solver);
    if (!s) throw OptionError("solver", "unknown solver '" + solver + "'");
    if (distortion) choose_solver(s->kind, *distortion, *this);
  }
}

std::optional<Eigen::Vector2d> essential_focal(const EstimateOptions& o, const TwoViewData& d, ModelKind kind) {
  if (kind != ModelKind::F || !o.essential()) return std::nullopt;
  return Eigen::Vector2d(*o.focal1_px / d.s1, *o.focal2_px / d.s2);
}

std::vector<int> quality_order(const std::vector<double>& scores, uint64_t seed) {
  for (size_t i = 0; i < scores.size(); ++i)
    if (!std::isfinite(scores[i]))
      throw InputError(std::string("score of correspondence ") + std::to_string(i) + " is not a finite number");
  if (scores.empty() || std::all_of(scores.begin(), scores.end(), [&](double s) { return s == scores[0]; }))
    return {};
  std::vector<int> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  // Ties (coarse scores) in a random order: in input order they could be one corner of the
  // image (matches listed by keypoint), and PROSAC's first samples would all come from there.
  std::mt19937_64 rng(seed ^ 0x5bd1e9955bd1e995ull);
  for (size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  return order;
}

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
  const std::optional<Eigen::Vector2d> focal = essential_focal(o, all, kind);
  const SolverInfo& solver = choose_solver(kind, mode, o);
  EstimatorSettings settings = settings_for(kind, mode, o);
  settings.focal = focal;
  settings.six_point = focal && o.essential_six_point();
  const SolverInfo* sampler_solver = &solver;
  r.solver = settings.six_point ? kE6lSolver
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

  const std::string family_name = focal ? "E" : model_kind_name(kind);
  if (auto why = degenerate_points(*d, {}, settings.threshold_px,
                                   "the " + std::to_string(d->size()) + " correspondences")) {
    r.failure = "no " + family_name + ": " + *why;
    return r;
  }

  if (o.lambda_selection == LambdaSelection::Voting && mode != DistortionMode::None) {
    KernelVotingOptions kv;
    kv.samples = o.voting_samples;
    kv.lambda_range = o.lambda_range;
    kv.seed = o.ransac.seed;
    // Votes need exact λ's: a sampled-λ generator's are its grid's.
    const SolverInfo& voter = solver.sampled_lambda ? minimal_solver(kind, mode) : solver;
    const auto peak = kernel_vote_lambda(*d, voter, kv);
    if (!peak) {
      r.failure = std::string("kernel voting with ") + voter.name + " found no real root in the λ range";
      return r;
    }
    r.voted_lambda = peak->lambda;
    settings.fixed_lambda = std::array<double, 2>{peak->lambda.x(), peak->lambda.y()};
    sampler_solver = &default_solver(kind, DistortionMode::None);
    r.solver = std::string(voter.name) + "+voting+" + (focal ? "e5" : sampler_solver->name);
  }

  const int m = focal ? (settings.six_point ? 6 : 5) : sampler_solver->sample_size;
  if (d->size() < m) {
    r.failure = "needs at least " + std::to_string(m) + " correspondences for " +
                (focal ? std::string(r.solver) : std::string(sampler_solver->name)) + ", has " + std::to_string(d->size());
    return r;
  }
  set_degeneracy_check(settings, *sampler_solver, o);
  TwoViewEstimator est(*d, *sampler_solver, settings);
  RansacOptions ro;
  ro.threshold = settings.threshold_px;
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
      std::vector<int> position(all.size(), -1);
      for (int j = 0; j < static_cast<int>(subset.size()); ++j) position[subset[j]] = j;
      for (int i : order)
        if (position[i] >= 0) ro.quality_order.push_back(position[i]);
    }
  }
  const auto result = ransac(est, ro);
  r.iterations = result.iterations;
  r.found_at = result.found_at;
  r.completions = result.completions;
  r.completions_kept = result.completions_kept;
  // A model is found when it has more inliers than the points that determine one: the family's
  // minimal sample (5 for H + λ even when a 4-point sampled-λ generator drew the hypotheses).
  // E + λ: 6 (e6l's sample).
  const int determining = settings.fixed_lambda ? m
                          : focal               ? 6
                                                : std::max(m, minimal_solver(kind, mode).sample_size);
  if (!result.found || static_cast<int>(result.inliers.size()) <= determining) {
    char at[32];
    std::snprintf(at, sizeof at, "%g", settings.threshold_px);  // 3 px, not std::to_string's 3.000000
    r.failure = std::string("no ") + (focal ? "E" : model_kind_name(kind)) + " with more than " + std::to_string(determining) +
                " inliers at " + at + " px";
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
    // Refine, re-evaluate the inliers, and once more on the new set if it changed. A result
    // is kept only if it lowers the MSAC cost over all correspondences, the criterion RANSAC
    // chose by: the refinement sees only the inliers and could trade some of them for λ.
    struct Polished {
      Hypothesis h;
      std::vector<int> inliers;
      double cost;
      std::vector<int> influential;  // drop_influential's: inliers left out of the fit
    };
    // RefinementOptions::influence_limit_sigmas. In-band outliers that fall where the
    // epipolar geometry is most sensitive to λ can pull the separate λ's along the shallow valley
    // between them: on rendered scenes (bench_estimate_synthetic, F separate) one such outlier
    // among 250 inliers moved λ2 by 3σ, while no true inlier moved it by more than 0.62σ
    // (leave-one-out, 30 scenes, 7,500 inliers). The fit leaves out the most influential inlier
    // while one moves λ by more than the limit; the reported inliers leave it out too.
    auto drop_influential = [&](Polished& p, const RefineOptions& ropt) {
      const double limit = o.refinement.influence_limit_sigmas;
      if (!(limit > 0.0)) return;
      std::vector<int> fit = p.inliers, dropped;
      const int most = static_cast<int>(fit.size()) / kInliersPerInfluential;
      TwoViewModel model = p.h.model;
      for (int k = 0; k < most; ++k) {
        RefineOptions io = ropt;
        io.max_iterations = 0;
        io.lambda_sigma = io.lambda_influence = true;
        RefineSummary s;
        refine_model(model, *d, fit, io, &s);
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
        const TwoViewModel refitted = refine_model(model, *d, fit, ropt, &rs);
        if (!rs.usable || !est.plausible(refitted)) return;  // p unchanged
        model = refitted;
      }
      if (dropped.empty()) return;
      const Hypothesis h = make_hypothesis(model, kind);
      std::vector<int> kept = inliers_of(est, h, settings.threshold_px);
      std::sort(dropped.begin(), dropped.end());
      std::erase_if(kept, [&](int i) { return std::binary_search(dropped.begin(), dropped.end(), i); });
      p = Polished{h, std::move(kept), msac_cost(est, h, settings.threshold_px), std::move(dropped)};
    };
    auto polish = [&](const Hypothesis& from, const std::vector<int>& from_inliers, DistortionMode refine_mode,
                      int rounds = 2, int iterations = 0) {
      RefineOptions ropt = RefineOptions::for_family(kind, refine_mode, settings.threshold_px, o.lambda_range,
                                                     iterations > 0 ? iterations : o.refinement.max_iterations);
      ropt.focal = focal;
      Polished p{from, from_inliers, msac_cost(est, from, settings.threshold_px), {}};
      for (int round = 0; round < rounds; ++round) {
        RefineSummary summary;
        const TwoViewModel refined = refine_model(p.h.model, *d, p.inliers, ropt, &summary);
        if (!summary.usable || !est.plausible(refined)) break;
        const Hypothesis h = make_hypothesis(refined, kind);
        const double cost = msac_cost(est, h, settings.threshold_px);
        if (!(cost <= p.cost)) break;
        std::vector<int> new_inliers = inliers_of(est, h, settings.threshold_px);
        const bool same = new_inliers == p.inliers;
        p = Polished{h, std::move(new_inliers), cost, {}};
        if (same) break;
      }
      if (refine_mode != DistortionMode::None) drop_influential(p, ropt);
      return p;
    };
    Polished polished = polish(best, inliers, mode);
    std::optional<Polished> pinhole;  // the refined pinhole model, for the distortion test
    bool pinhole_chance_fit = false;  // its search was unlikely to draw a clean sample (possible_chance_fit)
    if (mode != DistortionMode::None && !settings.fixed_lambda) {
      // A pinhole RANSAC, refined without λ. It is also a second start, refined then with λ:
      // on nearly undistorted real pairs with a dominant plane, the distortion family's best
      // F can sit in a basin next to a wrong epipolar geometry that the pinhole search does
      // not see, and an H's λ can be bought by a few outliers.
      EstimatorSettings pin_settings = settings_for(kind, DistortionMode::None, o);
      pin_settings.focal = focal;
      if (kind == ModelKind::F && !focal) pin_settings.non_minimal = find_solver("f8");
      const SolverInfo& pin_solver = default_solver(kind, DistortionMode::None);
      set_degeneracy_check(pin_settings, pin_solver, o);
      TwoViewEstimator pin_est(*d, pin_solver, pin_settings);
      // No more samples than the main search drew: under strong distortion the pinhole model
      // finds few inliers and would otherwise run to the iteration cap for nothing.
      RansacOptions pin_ro = ro;
      pin_ro.max_iterations = std::max(1, r.iterations);
      const auto pin = ransac(pin_est, pin_ro);
      if (pin.found && static_cast<int>(pin.inliers.size()) > pin_est.sample_size()) {
        pinhole = polish(pin.model, pin.inliers, DistortionMode::None);
        pinhole_chance_fit = possible_chance_fit(static_cast<int>(pinhole->inliers.size()), d->size(),
                                                 pin_est.sample_size(), pin.iterations);
        // The distortion family contains the pinhole model (λ = 0): refined from the pinhole
        // optimum too, it can only improve on it (polish keeps a step only if the cost drops),
        // so the better of the two starts never ends above the pinhole's cost.
        const Polished p1 = polish(pinhole->h, pinhole->inliers, mode);
        if (p1.cost < polished.cost) polished = p1;
      }
    }
    // Separate λ1, λ2 must beat one shared λ by more than the extra parameter is worth (BIC, as
    // below): on repetitive texture or few inliers a second λ can buy mismatches. The shared
    // model is refined from the mean of the two, unless they are kClearlySeparate standard
    // deviations of their difference apart.
    DistortionMode kept_mode = mode;
    // The separate model's certainty, also the result's when that model is kept.
    std::optional<LambdaCertainty> separate_certainty;
    if (mode == DistortionMode::Separate && o.distortion_test && !settings.fixed_lambda) {
      separate_certainty =
          lambda_certainty(polished.h.model, *d, polished.inliers, kind, mode, settings.threshold_px, o);
      const std::optional<double> z = lambda_separation(*separate_certainty);
      const double rms = rms_of(est, polished.h, polished.inliers);
      if (z && *z >= kClearlySeparate) {
        r.separate_test = bic_test(std::numeric_limits<double>::quiet_NaN(), polished.cost, 1, rms,
                                   polished.inliers.size());
        r.separate_test->distortion_kept = true;
      } else {
        TwoViewModel mean = polished.h.model;
        mean.lambda1 = mean.lambda2 = 0.5 * (mean.lambda1 + mean.lambda2);
        // One short round on the separate model's inliers (a comparison of two fits to the same
        // points; the mean is close to the shared optimum): 10 LM iterations.
        const Polished shared = polish(make_hypothesis(mean, kind), polished.inliers, DistortionMode::Shared, 1, 10);
        r.separate_test = bic_test(shared.cost, polished.cost, 1, rms, polished.inliers.size());
        if (!r.separate_test->distortion_kept) {
          polished = shared;
          kept_mode = DistortionMode::Shared;
          separate_certainty.reset();
        }
      }
      r.separate_test->lambda_difference_sigmas = z;
    }
    // How sure is λ? Its standard deviation at the distortion model's optimum. A λ the
    // inliers cannot fix (near-identity motion, a small radial range) is flagged as not
    // determined, whichever model the distortion test below then keeps: a pinhole model's
    // λ = 0 is then "cannot tell", not a measured zero, and a distortion model's λ is the best
    // fit for the geometry, not a measurement of the lens. (Replacing such a model by the
    // pinhole one cost ground-truth accuracy on distorted real pairs: booksh 12.0 → 27.7 px,
    // adam 2.5 → 17.9 px.)
    r.lambda = separate_certainty ? *separate_certainty
                                  : lambda_certainty(polished.h.model, *d, polished.inliers, kind, kept_mode,
                                                     settings.threshold_px, o);
    // A λ its inliers fix (σ within max_lambda_sigma) and that is kSignificantLambda σ or more
    // from 0, whatever the doubts below: the distortion test's guard is not for it.
    const bool significant = kind == ModelKind::H && r.lambda.determined && r.lambda.sigma &&
                             (std::abs(polished.h.model.lambda1) >= kSignificantLambda * r.lambda.sigma->x() ||
                              std::abs(polished.h.model.lambda2) >= kSignificantLambda * r.lambda.sigma->y());
    if (r.lambda.determined)
      if (auto why = lambda_doubt(polished.h.model, *d, polished.inliers, kind, kept_mode, settings.threshold_px, m,
                                  r.iterations, o)) {
        r.lambda.determined = false;
        r.lambda.reason = *why;
      }
    if (pinhole && o.distortion_test) {
      // The extra λ parameters must buy more than ln(n) σ̂² each; a λ that is not determined
      // also at least kUndeterminedLambdaGain of the pinhole cost: otherwise it is fitted noise
      // or a few outliers it bought (clean booksh, 41 matches: λ +0.16 kept by BIC alone, 4.7 px
      // from the ground truth against the pinhole model's 1.3 px; bench_estimate_real: clean
      // pairs no worse than USAC 8 → 9 of 11).
      DistortionTest t = bic_test(pinhole->cost, polished.cost, kept_mode == DistortionMode::Shared ? 1 : 2,
                                  rms_of(est, polished.h, polished.inliers), polished.inliers.size());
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
      const bool chance_fit =
          pinhole_chance_fit || possible_chance_fit(static_cast<int>(polished.inliers.size()), d->size(), m, r.iterations);
      if (!r.lambda.determined && !significant && !chance_fit) {
        t.penalty = std::max(t.penalty, kUndeterminedLambdaGain * t.pinhole_cost);
        t.distortion_kept = t.pinhole_cost - t.distortion_cost > t.penalty;
      }
      if (!t.distortion_kept) polished = *pinhole;
      r.distortion_test = t;
    }
    r.refined = polished.h.model.M != best.model.M || polished.h.model.lambda1 != best.model.lambda1;
    best = polished.h;
    r.influential = std::move(polished.influential);
    inliers = std::move(polished.inliers);
  }
  if (auto why = degenerate_points(*d, inliers, settings.threshold_px,
                                   "its " + std::to_string(inliers.size()) + " inliers")) {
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

namespace {

// Fewer correspondences left than this, or an H with fewer inliers: no second motion. An H's
// λ is determined only with at least 15 inliers on each side of the centre (lambda_doubt's
// halves), so the search also stops once no H with this many is likely
// (h_min_inliers_of_interest): on the real pairs of bench_estimate_real a full search among
// the leftovers made the estimate 1.5× slower.
constexpr int kMinSecondMotion = 30;
// ... and the H must hold this share of the leftovers: the next motion of a scene (a planar
// object in front of a static background) is most of what the reported model leaves, the rest
// are mismatches. Proving that no H with 30 of some 170 leftovers exists ran the search to its
// iteration cap (7,000 samples at 0.999 confidence): 233 of the 1435 ms of radmatch pair on a
// real whiteboard pair, whose H holds all but one of its inliers on one side of the centre.
constexpr double kSecondMotionShare = 0.25;

// TwoViewEstimate::second_motion: when the reported model's λ is not determined, an H among
// the correspondences that it does not explain, with every check of its λ.
void search_second_motion(const TwoViewData& data, DistortionMode mode, const EstimateOptions& o,
                          const std::vector<int>& order, TwoViewEstimate& rep) {
  const ModelEstimate* reported = rep.reported_model();
  if (!reported || reported->lambda_certainty.determined) return;
  // The reported model's inliers only: F of a static background (no baseline to speak of) also
  // passes through many of the object's points by chance.
  std::vector<char> explained(data.size(), 0);
  for (const int i : reported->inlier_indices) explained[i] = 1;
  std::vector<int> remaining;
  for (int i = 0; i < static_cast<int>(data.size()); ++i)
    if (!explained[i]) remaining.push_back(i);
  if (static_cast<int>(remaining.size()) < kMinSecondMotion) return;
  SecondMotion sm;
  sm.remaining = static_cast<int>(remaining.size());
  EstimateOptions ho = o;
  ho.ransac.h_min_inliers_of_interest =
      std::max({o.ransac.h_min_inliers_of_interest, kMinSecondMotion,
                static_cast<int>(std::ceil(kSecondMotionShare * static_cast<double>(remaining.size())))});
  const FamilyResult h = estimate_family(data, remaining, ModelKind::H, mode, ho, order);
  if (!h.found)
    sm.failure = h.failure;
  else if (static_cast<int>(h.inliers.size()) < kMinSecondMotion)
    sm.failure = "an H with " + std::to_string(h.inliers.size()) + " inliers, fewer than " +
                 std::to_string(kMinSecondMotion);
  else
    sm.model = to_model_estimate(h, ModelKind::H, o, rep.images[0], rep.images[1]);
  rep.second_motion = std::move(sm);
}

}  // namespace

TwoViewData normalised_data(const EstimateInput& in) {
  TwoViewData data;
  data.s1 = in.image1.scale;
  data.s2 = in.image2.scale;
  for (size_t i = 0; i < in.x1.size(); ++i) {
    data.x1.push_back((in.x1[i] - in.image1.center) / in.image1.scale);
    data.x2.push_back((in.x2[i] - in.image2.center) / in.image2.scale);
  }
  return data;
}

TwoViewEstimate estimate_two_view(const EstimateInput& in, const EstimateOptions& o) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  TwoViewEstimate out;
  TwoViewEstimate& rep = out;
  rep.images = {in.image1, in.image2};
  const TwoViewData data = normalised_data(in);
  for (size_t i = 0; i < in.x1.size(); ++i) rep.matches.push_back({in.x1[i], in.x2[i]});
  const DistortionMode mode = o.distortion.value_or(default_distortion(in.image1, in.image2));
  rep.distortion = mode;
  rep.lambda_selection = o.lambda_selection;
  if (!in.scores.empty() && in.scores.size() != in.x1.size())
    throw InputError("EstimateInput: " + std::to_string(in.scores.size()) + " scores for " +
                     std::to_string(in.x1.size()) + " correspondences");
  const std::vector<int> order = quality_order(in.scores, o.ransac.seed);
  rep.sampling = order.empty() ? Sampling::Uniform : Sampling::Prosac;
  if (o.essential()) {
    rep.focal_px = Eigen::Vector2d(*o.focal1_px, *o.focal2_px);
    rep.focal_source = o.focal_source;
  }

  auto run = [&](ModelKind kind, const std::vector<int>& subset) {
    const auto t = std::chrono::steady_clock::now();
    FamilyResult r = estimate_family(data, subset, kind, mode, o, order);
    rep.timing_ms.emplace_back(std::string("estimate_") + rep.kind_name(kind), elapsed_ms(t));
    if (r.found) {
      rep.models[kind] = to_model_estimate(r, kind, o, in.image1, in.image2);
      if (const auto focal = essential_focal(o, data, kind))
        rep.models[kind].essential = essential_of(r, data, *focal, o);
    } else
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
  if (o.model == ModelRequest::F || o.model == ModelRequest::E || o.model == ModelRequest::H) {
    const ModelKind kind = o.model == ModelRequest::H ? ModelKind::H : ModelKind::F;
    const FamilyResult r = run(kind, {});
    out.found = r.found;
    if (!r.found) out.failure = r.failure;
    // E alone: its λ is cross-checked against an H among its inliers, as in auto (the H is
    // not reported). On a real fisheye whose camera mostly turns, E alone reported λ −0.164 ±
    // 0.006 and 0 ± 0.007 against a calibrated −0.394; the H check refuses both.
    if (o.model == ModelRequest::E && r.found) {
      // An H with fewer than kDominantPlane of E's inliers leaves E's λ as it is (lambda_checks.h),
      // so its search stops once no such H is likely: on general scenes the full search cost
      // 9× the E estimate itself.
      EstimateOptions ho = o;
      ho.ransac.h_min_inliers_of_interest =
          std::max(o.ransac.h_min_inliers_of_interest, static_cast<int>(std::ceil(kDominantPlane * r.inliers.size())));
      const auto t = std::chrono::steady_clock::now();
      const FamilyResult h = estimate_family(data, r.inliers, ModelKind::H, mode, ho, order);
      rep.timing_ms.emplace_back("estimate_H_check", elapsed_ms(t));
      if (h.found) {
        ModelEstimate hm = to_model_estimate(h, ModelKind::H, o, in.image1, in.image2);
        cross_check_with_h(rep, hm, static_cast<double>(h.inliers.size()) / r.inliers.size(), o);
      }
    }
  } else {
    // Both (Kukelova et al. 2015 §5.2.2): F on all correspondences, then H among F's inliers.
    const FamilyResult f = run(ModelKind::F, {});
    const FamilyResult h = run(ModelKind::H, f.found ? f.inliers : std::vector<int>{});
    if (f.found && h.found) {
      rep.seed_score = static_cast<double>(h.inliers.size()) / f.inliers.size();
      cross_check_with_h(rep, rep.models.at(ModelKind::H), *rep.seed_score, o);
    }
    if (o.model == ModelRequest::FH) {
      out.found = f.found;
      if (!f.found) out.failure = f.failure;
    } else {
      char why[200];
      const char* fname = rep.kind_name(ModelKind::F);
      std::optional<ModelKind> selected;
      if (rep.seed_score && *rep.seed_score >= o.seed_score_cutoff) {
        selected = ModelKind::H;
        std::snprintf(why, sizeof why,
                      "seed score %.3f >= %.2f: the %s inliers are explained by a homography (a plane or a "
                      "pure rotation), so %s is not determined",
                      *rep.seed_score, o.seed_score_cutoff, fname, fname);
      } else if (rep.seed_score) {
        selected = ModelKind::F;
        std::snprintf(why, sizeof why, "seed score %.3f < %.2f: the scene has 3D structure", *rep.seed_score,
                      o.seed_score_cutoff);
      } else if (f.found) {
        selected = ModelKind::F;
        std::snprintf(why, sizeof why, "no homography among the %s inliers", fname);
      } else if (h.found) {
        selected = ModelKind::H;
        std::snprintf(why, sizeof why, "no %s found; H on all correspondences", fname);
      }
      if (selected) rep.selection = ModelSelection{*selected, why};
      out.found = rep.selection.has_value();
      if (!out.found) out.failure = f.failure + "; " + h.failure;
    }
  }
  if (out.found && o.second_motion && mode != DistortionMode::None) {
    const auto t = std::chrono::steady_clock::now();
    search_second_motion(data, mode, o, order, rep);
    if (rep.second_motion) rep.timing_ms.emplace_back("estimate_second_motion", elapsed_ms(t));
  }
  rep.timing_ms.emplace_back("total", elapsed_ms(start));
  return out;
}

}  // namespace radmatch
