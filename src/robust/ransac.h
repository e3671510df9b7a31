// One generic LO-RANSAC (Chum et al. 2003) with MSAC scoring, driven by small estimator types
// in the style of COLMAP's estimators. An estimator provides:
//
//   using Model = ...;
//   int sample_size() const;                  // minimal sample
//   int num_data() const;
//   void generate(std::span<const int> sample, std::vector<Model>* models) const;
//   double residual2(const Model& m, int i) const;   // squared residual, +inf if undefined
//   // optional: residual2 where it is below t2, any value ≥ t2 where it is not (all that the
//   // truncated score and the inlier test need; it may stop computing once it knows)
//   double residual2_below(const Model& m, int i, double t2) const;
//   void local_optimize(const Model& m, std::span<const int> inliers,
//                       std::vector<Model>* models) const;   // candidates from the inliers
//   // optional: the same for the final model's steps (RansacOptions::final_local_steps), when
//   // they should try more than the search's
//   void local_optimize_final(const Model& m, std::span<const int> inliers,
//                             std::vector<Model>* models) const;
//   // optional: more hypotheses when a sample's model is the new best (DEGENSAC's completion
//   // of a degenerate sample, robust/degeneracy.h), with that best after its local
//   // optimisation; called only then, as in Chum et al. 2005, so that its cost is negligible
//   void complete_degenerate(std::span<const int> sample, const Model& best,
//                            std::vector<Model>* models) const;
//
// Scoring is truncated quadratic, cost = Σ min(r², t²); a hypothesis is abandoned as soon as
// its partial cost exceeds the best one (exact: the cost only grows), or earlier by Wald's
// sequential probability ratio test (Chum & Matas 2008) on the points in a random order: a
// point is consistent with a good model with probability ε (the best model's inlier ratio)
// and with a bad one with probability δ (estimated from the rejected ones); the test rejects
// when the likelihood ratio exceeds A, wrongly at most once in A good models. Termination is
// adaptive: k = log(1 − confidence) / log(1 − wᵐ) with w the best model's inlier ratio.
//
// Sampling is uniform, or PROSAC's (Chum & Matas 2005, robust/sampler.h) when the options give
// the data's quality order: samples from the best-ranked data first, uniform in the end. The
// termination stays the one above, over all the data, not PROSAC's own (non-randomness and
// maximality within the top n): it never stops before uniform sampling would with the model
// found, so PROSAC finds a good model sooner (result.found_at) but cannot stop on a wrong
// ranking's early consensus. The search ends at the same k either way once the same model is
// found; what PROSAC saves is the samples (and local optimisations) before it, and when the
// cap is below k it finds models uniform sampling misses.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "robust/sampler.h"

namespace radmatch {

struct RansacOptions {
  double threshold = 1.0;  // on the residual (not squared), in the estimator's units
  double confidence = 0.999;
  int max_iterations = 10000;
  int min_iterations = 0;
  uint64_t seed = 0;
  bool local_optimization = true;
  int max_local_steps = 3;  // LO repeats while it improves the score
  // ... during the search, and while its inlier set grows by at least this share per step: a
  // step that gains little is on a model that later samples will likely replace, one that
  // gains much is on its way to the model RANSAC is looking for (0: every improvement).
  double local_growth_to_continue = 0.0;
  // Once more from the final best model, with up to this many steps and no growth condition
  // (0: not again): with a cheap LO during the search a thorough one at the end.
  int final_local_steps = 0;
  bool sprt = true;
  double sprt_A = 1000.0;
  // Models with fewer inliers than this are of no interest (e.g. radmatch rank's
  // --min-inliers): while the best has fewer, the adaptive termination counts as if it had
  // this many, so the search stops once a model this good would have been found with the
  // given confidence, instead of running to the iteration cap on an unrelated pair.
  int min_inliers_of_interest = 0;
  // PROSAC: the data indices by decreasing quality (a permutation of [0, num_data), best
  // first); empty: uniform sampling, the same samples for a seed as before PROSAC existed.
  std::vector<int> quality_order;
  double prosac_growth_samples = 200000.0;  // T_N: PROSAC is uniform after about this many
};

template <typename Model>
struct RansacResult {
  bool found = false;
  Model model{};
  double cost = std::numeric_limits<double>::infinity();
  std::vector<int> inliers;
  int iterations = 0;
  int local_optimizations = 0;
  int found_at = 0;     // the iteration whose sample gave the best model (before LO); 0: none
  bool prosac = false;  // the samples were PROSAC's
  int completions = 0;       // complete_degenerate calls that gave models
  int completions_kept = 0;  // of them, those whose model became the new best
};

// Iterations needed to draw one all-inlier sample of size m with the given confidence.
inline int ransac_iterations_needed(int num_inliers, int num_data, int m, double confidence, int cap) {
  if (num_data <= 0 || num_inliers <= 0) return cap;
  const double w = static_cast<double>(num_inliers) / num_data;
  const double p_good = std::pow(w, m);
  if (p_good >= 1.0 - 1e-15) return 0;
  const double denom = std::log1p(-p_good);
  if (!(denom < 0.0)) return cap;
  const double k = std::log(1.0 - confidence) / denom;
  return k >= cap ? cap : static_cast<int>(std::ceil(k));
}

// The chance that at least one of `iterations` random samples of size m was all inliers, with
// num_inliers of num_data right: 1 − (1 − wᵐ)^k. Low for a model RANSAC found anyway: it may
// be a chance fit of a few points.
inline double clean_sample_probability(int num_inliers, int num_data, int m, int iterations) {
  if (num_data <= 0 || num_inliers <= 0) return 0.0;
  const double p_good = std::pow(static_cast<double>(std::min(num_inliers, num_data)) / num_data, m);
  if (p_good >= 1.0) return 1.0;
  return -std::expm1(iterations * std::log1p(-p_good));
}

namespace detail {

template <class E>
double residual2_below(const E& est, const typename E::Model& m, int i, double t2) {
  if constexpr (requires { est.residual2_below(m, i, t2); })
    return est.residual2_below(m, i, t2);
  else
    return est.residual2(m, i);
}

template <class E>
double msac_cost(const E& est, const typename E::Model& m, double t2, double bound) {
  double cost = 0.0;
  const int n = est.num_data();
  for (int i = 0; i < n; ++i) {
    const double r2 = residual2_below(est, m, i, t2);
    cost += r2 < t2 ? r2 : t2;
    if (cost >= bound) return std::numeric_limits<double>::infinity();
  }
  return cost;
}

// The state of the sequential test across hypotheses.
struct Sprt {
  double epsilon = 0.0, delta = 0.05, log_A = 0.0;
  double log_consistent = 0.0, log_inconsistent = 0.0;  // per-point increments of the log ratio
  double consistent_seen = 0.0, tested_seen = 0.0;       // of rejected models, for δ
  bool active = false;
  void set(double eps) {
    epsilon = eps;
    active = epsilon > 1.5 * delta && epsilon < 1.0;
    if (!active) return;
    log_consistent = std::log(delta / epsilon);
    log_inconsistent = std::log((1.0 - delta) / (1.0 - epsilon));
  }
  void rejected(int consistent, int tested) {
    consistent_seen += consistent;
    tested_seen += tested;
    if (tested_seen >= 200) delta = std::clamp(consistent_seen / tested_seen, 0.005, 0.5);
    set(epsilon);
  }
};

// MSAC cost with the bound and the sequential test over points in `order`; +inf on rejection.
template <class E>
double msac_cost_sprt(const E& est, const typename E::Model& m, double t2, double bound, std::span<const int> order,
                      Sprt& sprt) {
  double cost = 0.0, llr = 0.0;
  int consistent = 0, tested = 0;
  for (int i : order) {
    const double r2 = residual2_below(est, m, i, t2);
    ++tested;
    if (r2 < t2) {
      cost += r2;
      ++consistent;
      llr += sprt.log_consistent;
    } else {
      cost += t2;
      llr += sprt.log_inconsistent;
    }
    if (cost >= bound) return std::numeric_limits<double>::infinity();
    if (sprt.active && llr > sprt.log_A) {
      sprt.rejected(consistent, tested);
      return std::numeric_limits<double>::infinity();
    }
  }
  return cost;
}

template <class E>
void collect_inliers(const E& est, const typename E::Model& m, double t2, std::vector<int>* inliers) {
  inliers->clear();
  for (int i = 0, n = est.num_data(); i < n; ++i)
    if (residual2_below(est, m, i, t2) < t2) inliers->push_back(i);
}

}  // namespace detail

// The MSAC cost of a model over all the data, Σ min(r², t²), with t the threshold.
template <class E>
double msac_cost(const E& est, const typename E::Model& m, double threshold) {
  return detail::msac_cost(est, m, threshold * threshold, std::numeric_limits<double>::infinity());
}

// The data with a residual below the threshold.
template <class E>
std::vector<int> inliers_of(const E& est, const typename E::Model& m, double threshold) {
  std::vector<int> inliers;
  detail::collect_inliers(est, m, threshold * threshold, &inliers);
  return inliers;
}

template <class E>
RansacResult<typename E::Model> ransac(const E& est, const RansacOptions& opt) {
  using Model = typename E::Model;
  RansacResult<Model> best;
  const int n = est.num_data(), m = est.sample_size();
  if (n < m || m <= 0) return best;
  const double t2 = opt.threshold * opt.threshold;
  UniformSampler sampler(n, opt.seed);
  // PROSAC draws from its own generator; `sampler` still shuffles the order of the sequential
  // test, so that order is the same with either sampling.
  std::optional<ProsacSampler> prosac;
  if (!opt.quality_order.empty()) {
    if (static_cast<int>(opt.quality_order.size()) != n)
      throw std::invalid_argument("RansacOptions::quality_order: not one index per datum");
    prosac.emplace(opt.quality_order, m, opt.seed ^ 0x9e3779b97f4a7c15ull, opt.prosac_growth_samples);
    best.prosac = true;
  }
  std::vector<int> sample(m), inliers;
  std::vector<Model> models, lo_models, completed;
  auto iterations_needed = [&](int inliers_found) {
    return ransac_iterations_needed(std::max(inliers_found, opt.min_inliers_of_interest), n, m, opt.confidence,
                                    opt.max_iterations);
  };
  int needed = opt.min_inliers_of_interest > 0 ? iterations_needed(0) : opt.max_iterations;
  // A fixed random order of the points for the sequential test.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(order[i], order[sampler.next() % static_cast<uint64_t>(i + 1)]);
  detail::Sprt sprt;
  sprt.log_A = std::log(opt.sprt_A);

  // Local optimisation around a new best model: keep any candidate that lowers the cost.
  auto local_optimize = [&](int max_steps, double growth_to_continue, bool final = false) {
    for (int step = 0; step < max_steps; ++step) {
      const size_t before = best.inliers.size();
      if (static_cast<int>(before) <= m) return;
      if constexpr (requires { est.local_optimize_final(best.model, std::span<const int>(best.inliers), &lo_models); }) {
        if (final)
          est.local_optimize_final(best.model, best.inliers, &lo_models);
        else
          est.local_optimize(best.model, best.inliers, &lo_models);
      } else {
        est.local_optimize(best.model, best.inliers, &lo_models);
      }
      ++best.local_optimizations;
      bool improved = false;
      for (const Model& cand : lo_models) {
        const double c = detail::msac_cost(est, cand, t2, best.cost);
        if (c < best.cost) {
          best.cost = c;
          best.model = cand;
          improved = true;
        }
      }
      if (!improved) return;
      detail::collect_inliers(est, best.model, t2, &best.inliers);
      if (static_cast<double>(best.inliers.size()) < (1.0 + growth_to_continue) * static_cast<double>(before)) return;
    }
  };

  for (int it = 0; it < opt.max_iterations && (it < needed || it < opt.min_iterations); ++it) {
    best.iterations = it + 1;
    if (prosac)
      prosac->sample(sample);
    else
      sampler.sample(sample);
    est.generate(sample, &models);
    bool new_best = false;
    for (const Model& cand : models) {
      const double c = detail::msac_cost_sprt(est, cand, t2, best.cost, order, sprt);
      if (c < best.cost) {
        best.cost = c;
        best.model = cand;
        best.found = true;
        best.found_at = it + 1;
        new_best = true;
      }
    }
    if (!new_best) continue;
    detail::collect_inliers(est, best.model, t2, &best.inliers);
    if (opt.local_optimization) local_optimize(opt.max_local_steps, opt.local_growth_to_continue);
    // The completion sees the model after LO: a sampled-λ generator's model has its grid's λ,
    // under which a plane of the scene is no homography of the sample's points; LO frees λ.
    if constexpr (requires { est.complete_degenerate(std::span<const int>(sample), best.model, &completed); }) {
      est.complete_degenerate(std::span<const int>(sample), best.model, &completed);
      if (!completed.empty()) ++best.completions;
      bool kept = false;
      for (const Model& cand : completed) {
        const double c = detail::msac_cost(est, cand, t2, best.cost);
        if (c < best.cost) {
          best.cost = c;
          best.model = cand;
          kept = true;
        }
      }
      if (kept) {
        ++best.completions_kept;
        detail::collect_inliers(est, best.model, t2, &best.inliers);
        if (opt.local_optimization) local_optimize(opt.max_local_steps, opt.local_growth_to_continue);
      }
    }
    if (opt.sprt) sprt.set(static_cast<double>(best.inliers.size()) / n);
    needed = iterations_needed(static_cast<int>(best.inliers.size()));
  }
  if (best.found && opt.local_optimization && opt.final_local_steps > 0) local_optimize(opt.final_local_steps, 0.0, true);
  if (best.found) detail::collect_inliers(est, best.model, t2, &best.inliers);
  return best;
}

}  // namespace radmatch
