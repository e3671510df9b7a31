#include "robust/two_view_estimator.h"

#include <Eigen/LU>
#include <cmath>

#include "camera/division_model.h"
#include "geometry/matrix3.h"
#include "robust/oriented_constraints.h"
#include "geometry/pixel_error.h"
#include "robust/degeneracy.h"
#include "robust/sampler.h"
#include "solvers/e5.h"
#include "solvers/e6l.h"

namespace radmatch {

Hypothesis make_hypothesis(const TwoViewModel& model, ModelKind kind) {
  Hypothesis h{model, Eigen::Matrix3d::Zero()};
  if (kind == ModelKind::H) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(model.M);
    if (lu.isInvertible()) h.inverse = lu.inverse();
  }
  return h;
}

bool TwoViewEstimator::plausible(const TwoViewModel& m) const {
  return m.M.allFinite() && settings_.lambda_range.contains(m);
}

// Sample points allowed on the wrong side of a hypothesis's orientation: a minimal fit to noisy
// points (and a sampled-λ fit at the grid's λ, not the scene's) can put one near an epipole
// on the other side. Strict, the check lost the best hypothesis of 1.5 % of outlier-free
// samples, and the separate-λ searches ended more than 0.02 off on 5 of 50 synthetic seeds
// instead of 1; with one allowed it keeps 99.9 % and still drops about two thirds of the
// hypotheses from contaminated samples. (On f9l1l2's models, whose λ's are solved from the
// same noisy 9 points, it cost more: 3 → 7 of 100 seeds off; those are not checked.)
constexpr int kOrientationMinority = 1;

void TwoViewEstimator::generate(std::span<const int> sample, std::vector<Model>* models) const {
  models->clear();
  constexpr int kMaxSample = 16;
  const int k = static_cast<int>(sample.size());
  if (k > kMaxSample) return;
  std::array<Eigen::Vector2d, kMaxSample> a, b;
  for (int j = 0; j < k; ++j) {
    a[j] = data_.x1[sample[j]];
    b[j] = data_.x2[sample[j]];
    if (settings_.fixed_lambda) {
      const auto pa = undistort(a[j], (*settings_.fixed_lambda)[0]);
      const auto pb = undistort(b[j], (*settings_.fixed_lambda)[1]);
      if (!pa || !pb) return;
      a[j] = *pa;
      b[j] = *pb;
    }
  }
  const SolverInfo* pin = settings_.pinhole;
  if (settings_.focal) {
    const double f1 = settings_.focal->x(), f2 = settings_.focal->y();
    if (e6l_hypotheses())
      e6l(std::span(a.data(), k), std::span(b.data(), k), f1, f2, &solutions_);
    else if (settings_.fixed_lambda || settings_.distortion == DistortionMode::None)
      e5(std::span(a.data(), k), std::span(b.data(), k), f1, f2, &solutions_);
    else
      e5_sampled_shared(std::span(a.data(), k), std::span(b.data(), k), f1, f2, &solutions_, grid_.span());
    for (TwoViewModel& m : solutions_) m.M = fundamental_from_essential(m.M, f1, f2);
    pin = nullptr;  // λ = 0 is on e5_sampled_shared's grid
  } else if (solver_.sampled_lambda) {
    sampled_on_grid(solver_.kind, solver_.distortion == DistortionMode::Separate, grid_.span(),
                    std::span(a.data(), k), std::span(b.data(), k), &solutions_);
  } else {
    solver_.solve(std::span(a.data(), k), std::span(b.data(), k), &solutions_);
  }
  const bool with_pinhole = pin && pin != &solver_ && pin->sample_size <= k;
  if (with_pinhole) {
    pin->solve(std::span(a.data(), pin->sample_size), std::span(b.data(), pin->sample_size), &pinhole_solutions_);
    solutions_.insert(solutions_.end(), pinhole_solutions_.begin(), pinhole_solutions_.end());
  }
  // solutions_[from_solver..] are the pinhole solver's, fitted to the first pin->sample_size points.
  const size_t from_solver = solutions_.size() - (with_pinhole ? pinhole_solutions_.size() : 0);
  // F's orientation check needs the rays of the sample points: it is run where the λ's are
  // given (the pinhole solvers' 0, a sampled grid's, a fixed λ), not solved from the sample.
  // An H fits its sample (nearly) exactly whatever its λ's, so every H is checked.
  const bool lambda_given = settings_.focal ? !e6l_hypotheses()
                                            : solver_.sampled_lambda || solver_.distortion == DistortionMode::None ||
                                                  settings_.fixed_lambda.has_value();
  for (size_t j = 0; j < solutions_.size(); ++j) {
    TwoViewModel m = solutions_[j];
    // Models that no scene in front of both cameras gives for the points they were solved from
    // (robust/oriented_constraints.h); the sample points under a fixed λ are undistorted.
    if (settings_.orientation_check) {
      const int fitted = j < from_solver ? k : pin->sample_size;
      const double l1 = settings_.fixed_lambda ? 0.0 : m.lambda1, l2 = settings_.fixed_lambda ? 0.0 : m.lambda2;
      const std::span<const Eigen::Vector2d> sa(a.data(), fitted), sb(b.data(), fitted);
      const bool consistent = settings_.kind == ModelKind::H
                                  ? homography_orientation_consistent(m.M, l1, l2, sa, sb)
                                  : !(lambda_given || j >= from_solver) ||
                                        epipolar_orientation_consistent(m.M, l1, l2, sa, sb, kOrientationMinority);
      if (!consistent) continue;
    }
    if (settings_.fixed_lambda) {
      m.lambda1 = (*settings_.fixed_lambda)[0];
      m.lambda2 = (*settings_.fixed_lambda)[1];
    }
    if (!plausible(m)) continue;
    Hypothesis h = make_hypothesis(m, settings_.kind);
    if (settings_.kind == ModelKind::H && h.inverse.isZero(0.0)) continue;
    models->push_back(h);
  }
}

void TwoViewEstimator::complete_degenerate(std::span<const int> sample, const Model& h,
                                           std::vector<Model>* models) const {
  models->clear();
  if (!settings_.degeneracy_check || settings_.kind != ModelKind::F || sample.size() != 7) return;
  std::array<Eigen::Vector2d, 7> a, b;
  for (int j = 0; j < 7; ++j) {
    a[j] = data_.x1[sample[j]];
    b[j] = data_.x2[sample[j]];
  }
  const auto plane = find_sample_plane(h.model, a, b, data_.s1, data_.s2, settings_.degeneracy_threshold_px);
  if (!plane) return;
  ParallaxOptions po;
  po.h_threshold_px = settings_.plane_threshold_px;
  po.f_threshold_px = settings_.threshold_px;
  po.max_pairs = settings_.parallax_pairs;
  const auto f = complete_by_parallax(plane->H, plane->H_inverse, h.model.lambda1, h.model.lambda2, data_, po,
                                      parallax_rng_, &parallax_points_);
  if (f && plausible(*f)) models->push_back(make_hypothesis(*f, settings_.kind));
}

void TwoViewEstimator::local_optimize(const Model& h, std::span<const int> inliers, std::vector<Model>* models) const {
  local_optimize_with(h, inliers, settings_.inner, models);
}

void TwoViewEstimator::local_optimize_final(const Model& h, std::span<const int> inliers,
                                            std::vector<Model>* models) const {
  local_optimize_with(h, inliers, settings_.final_inner ? settings_.final_inner : settings_.inner, models);
}

void TwoViewEstimator::local_optimize_with(const Model& h, std::span<const int> inliers, const SolverInfo* inner,
                                           std::vector<Model>* models) const {
  models->clear();
  if (!settings_.local_refinement) return;
  // An evenly strided subset keeps LO cheap on large inlier sets without biasing the spread.
  lo_points_.clear();
  const size_t n = inliers.size(), cap = static_cast<size_t>(settings_.lo_max_points);
  if (n <= cap) {
    lo_points_.assign(inliers.begin(), inliers.end());
  } else {
    for (size_t j = 0; j < cap; ++j) lo_points_.push_back(inliers[j * n / cap]);
  }
  RefineOptions opt = RefineOptions::for_family(settings_.kind, settings_.distortion, settings_.threshold_px,
                                                settings_.lambda_range, settings_.lo_iterations);
  opt.focal = settings_.focal;
  auto refine_from = [&](const TwoViewModel& start) {
    RefineSummary summary;
    const TwoViewModel refined = refine_model(start, data_, lo_points_, opt, &summary);
    if (summary.usable && plausible(refined)) models->push_back(make_hypothesis(refined, settings_.kind));
  };
  refine_from(h.model);
  if (inner && !settings_.fixed_lambda && static_cast<int>(lo_points_.size()) >= 2 * inner->sample_size) {
    UniformSampler sampler(static_cast<int>(lo_points_.size()), inner_seed_++);
    std::vector<int> pick(inner->sample_size);
    std::vector<Eigen::Vector2d> a(pick.size()), b(pick.size());
    for (int k = 0; k < settings_.inner_samples; ++k) {
      sampler.sample(pick);
      for (size_t j = 0; j < pick.size(); ++j) {
        a[j] = data_.x1[lo_points_[pick[j]]];
        b[j] = data_.x2[lo_points_[pick[j]]];
      }
      inner->solve(a, b, &solutions_);
      for (const TwoViewModel& m : solutions_)
        if (plausible(m)) models->push_back(make_hypothesis(m, settings_.kind));
    }
  }
  const SolverInfo* nm = settings_.non_minimal;
  if (nm && !settings_.fixed_lambda && static_cast<int>(lo_points_.size()) >= 2 * nm->sample_size) {
    lo_x1_.clear();
    lo_x2_.clear();
    for (int i : lo_points_) {
      lo_x1_.push_back(data_.x1[i]);
      lo_x2_.push_back(data_.x2[i]);
    }
    nm->solve(lo_x1_, lo_x2_, &solutions_);
    const std::vector<TwoViewModel> starts = solutions_;
    for (const TwoViewModel& m : starts)
      if (plausible(m)) refine_from(m);
  }
}

}  // namespace radmatch
