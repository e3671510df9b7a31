#include "pipeline/pooled_lambda.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <utility>

#include "geometry/matrix3.h"
#include "geometry/pixel_error.h"
#include "io/errors.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/lambda_checks.h"
#include "pipeline/number_text.h"
#include "refine/pooled_refinement.h"

namespace radmatch {

void PooledLambdaOptions::check() const {
  if (!(threshold_px > 0 && std::isfinite(threshold_px))) throw OptionError("threshold", "must be positive");
  if (min_inliers < 6) throw OptionError("min_inliers", "must be at least 6");
  if (!(max_lambda_sigma > 0 && std::isfinite(max_lambda_sigma)))
    throw OptionError("max_lambda_sigma", "must be positive");
  if (!(centre_sigma >= 0 && std::isfinite(centre_sigma))) throw OptionError("centre_sigma", "must be 0 or more");
  if (!lambda_range.valid()) throw OptionError("lambda_range", "must be MIN < MAX, both finite");
  if (!(seed_score_cutoff >= 0 && seed_score_cutoff <= 1)) throw OptionError("seed_score_cutoff", "must be in [0, 1]");
}

namespace {

// A correspondence's squared distance (compared with threshold²) under a model and one λ (image
// 1's 0 when it is a plane).
double distance2(ModelKind kind, bool plane, const Eigen::Matrix3d& M, double lambda, const TwoViewData& d, int q) {
  if (kind == ModelKind::F) return f_distance2(M, lambda, lambda, d.x1[q], d.x2[q], d.s1, d.s2);
  return h_distance2(M, adjugate(M), plane ? 0.0 : lambda, lambda, d.x1[q], d.x2[q], d.s1, d.s2);
}

// One pair as the pooled refinement takes it: all its correspondences (normalised) and, once
// chosen, the inliers' subset.
struct Candidate {
  size_t input = 0;     // index into the caller's pairs
  TwoViewData all;      // every correspondence
  ModelKind kind = ModelKind::H;
  bool plane = false;   // PooledPairInput::plane_to_image
  Eigen::Matrix3d M;    // current model
  std::vector<int> inliers;
};

// A plane's points as image 1 of a plane-to-image pair: centred on their mean and scaled to an
// RMS radius of 1/√2 (the normalisation of Hartley's DLT), with the scale s1 that makes the
// backward transfer error pixels of about the view's own size: image 2's RMS radius of the same
// points over the plane's, times s2. The symmetric error is then two errors of one size.
TwoViewData plane_data(const PooledPairInput& in, const ImageFrame& frame) {
  TwoViewData d;
  const size_t n = in.x1.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero(), mean2 = Eigen::Vector2d::Zero();
  for (size_t q = 0; q < n; ++q) {
    mean += in.x1[q] / static_cast<double>(n);
    mean2 += frame.normalize(in.x2[q]) / static_cast<double>(n);
  }
  double r1 = 0.0, r2 = 0.0;
  for (size_t q = 0; q < n; ++q) {
    r1 += (in.x1[q] - mean).squaredNorm() / static_cast<double>(n);
    r2 += (frame.normalize(in.x2[q]) - mean2).squaredNorm() / static_cast<double>(n);
  }
  r1 = std::sqrt(r1);
  r2 = std::sqrt(r2);
  if (!(r1 > 0) || !(r2 > 0)) return d;
  const double k = std::sqrt(0.5) / r1;
  for (size_t q = 0; q < n; ++q) {
    d.x1.push_back(k * (in.x1[q] - mean));
    d.x2.push_back(frame.normalize(in.x2[q]));
  }
  d.s2 = frame.scale;
  d.s1 = frame.scale * r2 / std::sqrt(0.5);
  return d;
}

// F and H of one pair disagreeing about λ beyond 3 σ of their difference and beyond
// max_difference (as `pair` checks them, lambda_checks.h): one of the two absorbs what the other
// fits (parallax, a plane's flow), and the pair is no evidence for either λ.
std::optional<std::string> families_disagree(const FamilyResult& f, const FamilyResult& h, double max_difference) {
  if (!f.found || !h.found) return std::nullopt;
  const auto& sf = f.lambda.sigma_fit ? f.lambda.sigma_fit : f.lambda.sigma;
  const auto& sh = h.lambda.sigma_fit ? h.lambda.sigma_fit : h.lambda.sigma;
  if (!sf || !sh) return std::nullopt;
  if (!lambdas_disagree(f.model.lambda1, sf->x(), h.model.lambda1, sh->x(), max_difference)) return std::nullopt;
  return "F and H disagree about lambda: " + fixed_text(f.model.lambda1, 3) + " +- " + fixed_text(sf->x(), 3) + " against " +
         fixed_text(h.model.lambda1, 3) + " +- " + fixed_text(sh->x(), 3);
}

PooledPair subset(const Candidate& c, const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  PooledPair p;
  p.kind = c.kind;
  p.M = c.M;
  p.plane_to_image = c.plane;
  p.data.s1 = c.all.s1;
  p.data.s2 = c.all.s2;
  for (int q : c.inliers) {
    p.data.x1.push_back(c.plane ? c.all.x1[q] : Eigen::Vector2d(c.all.x1[q] - shift));
    p.data.x2.push_back(c.all.x2[q] - shift);
  }
  return p;
}

std::vector<PooledPair> subsets(const std::vector<Candidate>& cs, const Eigen::Vector2d& shift = Eigen::Vector2d::Zero()) {
  std::vector<PooledPair> out;
  out.reserve(cs.size());
  for (const Candidate& c : cs) out.push_back(subset(c, shift));
  return out;
}

// The pooled λ's start: the median of the pairs' own λ's weighted by 1/σ² (a pair whose own
// estimate is loose, or went astray, barely moves it).
double weighted_median(std::vector<std::pair<double, double>> value_weight) {
  if (value_weight.empty()) return 0.0;
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double acc = 0.0;
  for (const auto& [v, w] : value_weight) {
    acc += w;
    if (acc >= 0.5 * total) return v;
  }
  return value_weight.back().first;
}

}  // namespace

PooledLambda estimate_pooled_lambda(const std::vector<PooledPairInput>& inputs, const ImageFrame& frame,
                                    const PooledLambdaOptions& o) {
  o.check();
  PooledLambda r;
  ImageInfo info;
  static_cast<ImageFrame&>(info) = frame;

  EstimateOptions eo;
  eo.threshold.f_px = eo.threshold.h_px = o.threshold_px;
  eo.lambda_range = o.lambda_range;
  eo.ransac.seed = o.seed;
  eo.distortion_test = false;  // each pair's own λ, however loose: the pooled fit weighs it
  eo.second_motion = false;
  eo.center_sigma = 0.0;       // the pooled estimate moves the centre itself
  eo.center_sigma_own = 0.0;
  eo.misfit_sigma = true;      // the pairs' radial misfit test (lambda_checks.cpp) refuses a pair below
  eo.pinhole_search.set(ModelKind::H, PinholeSearch::Radmatch);  // a plane pair's start, on its own units

  // 1. Each pair alone: its robust model with λ and its inliers.
  std::vector<Candidate> cands;
  std::vector<std::pair<double, double>> starts;  // (own λ, 1/σ²)
  for (size_t i = 0; i < inputs.size(); ++i) {
    const PooledPairInput& in = inputs[i];
    PooledPairEstimate pe;
    pe.view1 = in.view1;
    pe.view2 = in.view2;
    pe.kind = in.kind;
    pe.correspondences = static_cast<int>(in.x1.size());
    EstimateInput ei;
    ei.image1 = ei.image2 = info;
    ei.x1 = in.x1;
    ei.x2 = in.x2;
    const int needed = family_sample_sizes(in.kind, DistortionMode::Shared, eo).needed;
    if (pe.correspondences < std::max(needed, o.min_inliers)) {
      pe.failure = std::to_string(pe.correspondences) + " correspondences, fewer than " +
                   std::to_string(std::max(needed, o.min_inliers));
      r.pairs.push_back(pe);
      continue;
    }
    Candidate c;
    c.input = i;
    c.kind = in.kind;
    c.plane = in.plane_to_image;
    c.all = c.plane ? plane_data(in, frame) : normalised_data(ei);
    // A plane pair's robust start is its pinhole H (its λ is the view's alone, then refined);
    // a pair of views', its H or F with λ.
    FamilyResult f = c.all.size() == 0 ? FamilyResult{}
                                      : estimate_family(c.all, {}, in.kind,
                                                        c.plane ? DistortionMode::None : DistortionMode::Shared, eo);
    std::optional<std::string> refused;  // why the pair's own checks refuse its λ as evidence
    if (in.choose_kind && !c.plane) {
      const ModelKind other = in.kind == ModelKind::F ? ModelKind::H : ModelKind::F;
      FamilyResult g = estimate_family(c.all, {}, other, DistortionMode::Shared, eo);
      const FamilyResult& fr = in.kind == ModelKind::F ? f : g;
      const FamilyResult& hr = in.kind == ModelKind::F ? g : f;
      const bool h = hr.found && (!fr.found || hr.inliers.size() >= o.seed_score_cutoff * fr.inliers.size());
      refused = families_disagree(fr, hr, o.max_lambda_sigma);
      c.kind = pe.kind = h ? ModelKind::H : ModelKind::F;
      if (c.kind != in.kind) f = std::move(g);
    }
    if (!f.found) {
      pe.failure = f.failure.empty() ? "no model" : f.failure;
      r.pairs.push_back(pe);
      continue;
    }
    // A pair whose own checks refuse its λ for anything but looseness (its inliers' halves
    // disagree, F and H disagree, its samples were unlikely to be clean) is not a measurement of
    // the lens at all, however weakly: pooled, it pulls λ where its misfit goes (on rendered
    // forward motion three such pairs gave +0.161 ± 0.004 against −0.3). A loose λ (σ above the
    // limit, nothing else wrong) is what pooling is for.
    if (!c.plane && !f.lambda.determined && f.lambda.sigma && f.lambda.sigma->maxCoeff() <= o.max_lambda_sigma)
      refused = f.lambda.reason;
    // Radial structure in the residuals that one λ cannot fit (a second term μ r⁴ significant):
    // the pair's λ absorbs something else, typically the radial flow of a camera moving forward,
    // which an H with λ takes for a zoom and a lens (rendered forward motion, seed score 1.0: H
    // λ +0.164 ± 0.007 by its fit, ± 0.43 with its misfit part, against −0.3).
    if (!c.plane && !refused && f.lambda.sigma_misfit && f.lambda.sigma_misfit->maxCoeff() > 0)
      refused = "radial structure in its residuals that one lambda cannot fit (mu " + fixed_text(f.lambda.radial_mu, 3) +
                " +- " + fixed_text(f.lambda.radial_mu_sigma, 3) + ")";
    if (refused) {
      pe.inliers = static_cast<int>(f.inliers.size());
      pe.lambda_alone = f.model.lambda1;
      pe.failure = "its own lambda is refused: " + *refused;
      r.pairs.push_back(pe);
      continue;
    }
    pe.inliers = static_cast<int>(f.inliers.size());
    c.M = f.model.M;
    c.inliers = f.inliers;
    if (c.plane) {
      PooledRefineOptions alone;
      alone.loss_scale_px = o.threshold_px;
      alone.lambda_range = o.lambda_range;
      const PooledRefinement a = refine_pooled(std::vector<PooledPair>{subset(c)}, 0.0, alone);
      if (a.usable) {
        pe.lambda_alone = a.lambda;
        pe.lambda_sigma_alone = a.lambda_sigma;
        c.M = a.models.front();
      }
    } else {
      pe.lambda_alone = f.model.lambda1;
      const auto& s = f.lambda.sigma_fit ? f.lambda.sigma_fit : f.lambda.sigma;
      if (s) pe.lambda_sigma_alone = s->x();
    }
    if (pe.inliers < o.min_inliers) {
      pe.failure = std::to_string(pe.inliers) + " inliers, fewer than " + std::to_string(o.min_inliers);
      r.pairs.push_back(pe);
      continue;
    }
    if (pe.lambda_alone && pe.lambda_sigma_alone && std::isfinite(*pe.lambda_sigma_alone) && *pe.lambda_sigma_alone > 0)
      starts.emplace_back(*pe.lambda_alone, 1.0 / (*pe.lambda_sigma_alone * *pe.lambda_sigma_alone));
    r.pairs.push_back(pe);
    cands.push_back(std::move(c));
  }
  if (cands.size() < 2) {
    r.failure = std::to_string(cands.size()) + " of " + std::to_string(inputs.size()) +
                " pairs are usable (a model with enough inliers whose lambda its own checks do not refuse); the pooled "
                "estimate needs two";
    return r;
  }

  // 2. The joint refinement from the best of two starts (the pairs' weighted median and no
  // distortion), then the inliers chosen again at the pooled λ and refined once more.
  PooledRefineOptions ro;
  ro.loss_scale_px = o.threshold_px;
  ro.lambda_range = o.lambda_range;
  ro.lambda_sigma = false;
  std::optional<PooledRefinement> best;
  for (const double l0 : {weighted_median(starts), 0.0}) {
    const PooledRefinement p = refine_pooled(subsets(cands), l0, ro);
    if (p.usable && (!best || p.final_cost < best->final_cost)) best = p;
  }
  if (!best) {
    r.failure = "the joint refinement of " + std::to_string(cands.size()) + " pairs did not converge";
    return r;
  }
  const double t2 = o.threshold_px * o.threshold_px;
  for (size_t j = 0; j < cands.size(); ++j) {
    Candidate& c = cands[j];
    c.M = best->models[j];
    std::vector<int> in;
    for (int q = 0; q < c.all.size(); ++q)
      if (distance2(c.kind, c.plane, c.M, best->lambda, c.all, q) <= t2) in.push_back(q);
    c.inliers = in.size() >= static_cast<size_t>(o.min_inliers) ? in : std::vector<int>{};
  }
  ro.lambda_sigma = true;
  const PooledRefinement fit = refine_pooled(subsets(cands), best->lambda, ro);
  if (!fit.usable || !fit.lambda_sigma) {
    r.failure = "the joint refinement did not converge after the inliers were chosen again";
    return r;
  }
  r.found = true;
  r.lambda = fit.lambda;
  r.lambda_sigma_fit = *fit.lambda_sigma;
  {
    // The Birge ratio of the used pairs' own λ's about the pooled λ (PooledLambda::scatter_ratio).
    double chi2 = 0.0;
    int k = 0;
    for (const Candidate& c : cands) {
      const PooledPairEstimate& pe = r.pairs[c.input];
      if (c.inliers.empty() || !pe.lambda_alone || !pe.lambda_sigma_alone || !std::isfinite(*pe.lambda_sigma_alone))
        continue;
      const double z = (*pe.lambda_alone - fit.lambda) / std::max(*pe.lambda_sigma_alone, 1e-12);
      chi2 += z * z;
      ++k;
    }
    if (k >= 3) {
      r.scatter_ratio = std::sqrt(chi2 / (k - 1));
      if (*r.scatter_ratio > 1.0) r.lambda_sigma_fit = *r.lambda_sigma_fit * *r.scatter_ratio;
    }
  }
  r.rms_px = fit.rms_px;
  r.correspondences = fit.correspondences;
  for (size_t j = 0; j < cands.size(); ++j) {
    cands[j].M = fit.models[j];
    PooledPairEstimate& pe = r.pairs[cands[j].input];
    pe.inliers = static_cast<int>(cands[j].inliers.size());
    pe.used = !cands[j].inliers.empty();
    if (pe.used) pe.model = fit.models[j];
    if (!pe.used) pe.failure = "fewer than " + std::to_string(o.min_inliers) + " inliers at the pooled lambda";
    r.pairs_used += pe.used ? 1 : 0;
  }

  // 3. The centre as a nuisance: every view's centre moved by centre_sigma along x, then y (one
  // camera: all together), λ refitted from the result; the two moves in quadrature.
  ro.lambda_sigma = false;
  if (o.centre_sigma > 0) {
    double sq = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      const PooledRefinement m =
          refine_pooled(subsets(cands, o.centre_sigma * Eigen::Vector2d::Unit(axis)), fit.lambda, ro);
      sq += m.usable ? (m.lambda - fit.lambda) * (m.lambda - fit.lambda) : std::numeric_limits<double>::infinity();
    }
    r.lambda_sigma_centre = std::sqrt(sq);
  } else {
    r.lambda_sigma_centre = 0.0;
  }

  // 4. Two halves of the used pairs (in input order: for a sequence, its first and second half),
  // each pooled on its own from the joint result.
  std::vector<size_t> used;
  for (size_t j = 0; j < cands.size(); ++j)
    if (!cands[j].inliers.empty()) used.push_back(j);
  if (used.size() >= 2) {
    ro.lambda_sigma = true;
    std::array<std::optional<PooledRefinement>, 2> half;
    const size_t mid = used.size() / 2;
    for (int h = 0; h < 2; ++h) {
      std::vector<PooledPair> ps;
      for (size_t k = h == 0 ? 0 : mid; k < (h == 0 ? mid : used.size()); ++k) ps.push_back(subset(cands[used[k]]));
      const PooledRefinement p = refine_pooled(ps, fit.lambda, ro);
      if (p.usable && p.lambda_sigma && std::isfinite(*p.lambda_sigma)) half[h] = p;
    }
    if (half[0] && half[1]) {
      // Each half's covariance σ scaled by the whole set's scatter ratio, as the whole's is.
      const double scale = std::max(1.0, r.scatter_ratio.value_or(1.0));
      const double sa = scale * *half[0]->lambda_sigma, sb = scale * *half[1]->lambda_sigma;
      r.halves_lambda = std::array<double, 2>{half[0]->lambda, half[1]->lambda};
      r.halves_sigma = std::array<double, 2>{sa, sb};
      // As calibrate: the halves' difference beyond their σ's is an error the covariance does
      // not see (a lens the one-parameter model misfits, a board that is not flat); the whole
      // estimate's share of it, m²/2 = (Δ² − σa² − σb²)/4.
      const double d = half[0]->lambda - half[1]->lambda;
      r.lambda_sigma_spread = 0.5 * std::sqrt(std::max(0.0, d * d - sa * sa - sb * sb));
    }
  }
  r.lambda_sigma = std::sqrt(*r.lambda_sigma_fit * *r.lambda_sigma_fit +
                             *r.lambda_sigma_centre * *r.lambda_sigma_centre +
                             r.lambda_sigma_spread.value_or(0.0) * r.lambda_sigma_spread.value_or(0.0));

  // 5. Determined?
  if (!std::isfinite(*r.lambda_sigma)) {
    r.reason = "the pairs together do not determine lambda (its covariance is singular)";
  } else if (!r.halves_lambda) {
    r.reason = "too few pairs to compare two halves of them (" + std::to_string(r.pairs_used) + " used)";
  } else if (*r.lambda_sigma > o.max_lambda_sigma) {
    r.reason = "sigma(lambda) " + fixed_text(*r.lambda_sigma, 4) + " > " + fixed_text(o.max_lambda_sigma, 2) + " from " +
               std::to_string(r.pairs_used) + " pairs: the pairs do not fix the distortion";
  } else if (std::abs((*r.halves_lambda)[0] - (*r.halves_lambda)[1]) >
             3.0 * std::hypot((*r.halves_sigma)[0], (*r.halves_sigma)[1]) + o.max_lambda_sigma) {
    r.reason = "the two halves of the pairs disagree about lambda: " + fixed_text((*r.halves_lambda)[0], 3) + " +- " +
               fixed_text((*r.halves_sigma)[0], 3) + " against " + fixed_text((*r.halves_lambda)[1], 3) + " +- " +
               fixed_text((*r.halves_sigma)[1], 3);
  } else {
    r.lambda_determined = true;
  }
  return r;
}

}  // namespace radmatch
