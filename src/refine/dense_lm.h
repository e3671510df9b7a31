// A dense Levenberg–Marquardt loop for small problems (at most a few dozen parameters), without
// ceres::Problem's set-up (program, evaluator, ordering, manifold bookkeeping): for refine.cpp's
// one-model refinements, which RANSAC's local optimisation and the λ checks run by the
// thousand and whose Ceres fixed costs were about half of an estimate's time (issue 38).
// The steps are Ceres 2.1's (levenberg_marquardt_strategy.cc, trust_region_minimizer.cc):
//   (J̃ᵀJ̃ + D/μ) δ = −J̃ᵀr̃,  D = diag(J̃ᵀJ̃) clamped to [1e-6, 1e32],  μ₀ = 1e4;
// a step is kept when its gain ratio ρ = (actual decrease) / (the linear model's decrease
// −(gᵀδ + ½|J̃δ|²)) exceeds 1e-3, and then μ ← μ / max(1/3, 1 − (2ρ − 1)³) (Nielsen 1999),
// otherwise μ ← μ / v, v ← 2v; it stops at Ceres's default tolerances (relative cost change
// 1e-6, gradient max-norm 1e-10, step 1e-8 of |x|) or the iteration cap. Ceres's Jacobi column
// scaling is left out: with D = diag(J̃ᵀJ̃) it changes the step only through D's clamp.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

namespace radmatch {

struct DenseLmOptions {
  int max_iterations = 50;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_radius = 1e4;  // μ₀
};

struct DenseLmSummary {
  bool usable = false;  // the start could be evaluated
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;  // as Ceres counts them: the start is iteration 0, each step tried one more
};

// The problem P, at its current parameters x (robustified residuals r̃ and Jacobian J̃ in the
// tangent coordinates of x, cost ½|r̃|²):
//   struct Point { double cost; Eigen::VectorXd r; Eigen::MatrixXd J; };
//   std::optional<Point> linearise(bool jacobian);  // at x; J empty without `jacobian`
//   bool try_step(const Eigen::VectorXd& delta);     // x ← x ⊞ δ, remembering the old x
//   void undo();                                     // back to the x before try_step
//   double norm() const;                             // |x|, for the step tolerance
template <class P>
DenseLmSummary dense_lm(P& problem, const DenseLmOptions& o) {
  DenseLmSummary s;
  auto at = problem.linearise(true);
  if (!at) return s;
  s.usable = true;
  s.initial_cost = s.final_cost = at->cost;
  s.iterations = 1;
  double radius = o.initial_radius, decrease = 2.0;
  for (int it = 0; it < o.max_iterations; ++it) {
    const Eigen::VectorXd g = at->J.transpose() * at->r;
    if (!(g.template lpNorm<Eigen::Infinity>() > o.gradient_tolerance)) break;
    const Eigen::MatrixXd A = at->J.transpose() * at->J;
    Eigen::MatrixXd lhs = A;
    lhs.diagonal() += A.diagonal().cwiseMax(1e-6).cwiseMin(1e32) / radius;
    const Eigen::VectorXd delta = lhs.ldlt().solve(-g);
    ++s.iterations;
    if (!delta.allFinite()) break;
    if (delta.norm() <= o.parameter_tolerance * (problem.norm() + o.parameter_tolerance)) break;
    const double model_decrease = -(g.dot(delta) + 0.5 * (at->J * delta).squaredNorm());
    std::optional<typename std::decay_t<decltype(*at)>> next;
    if (problem.try_step(delta)) next = problem.linearise(false);
    const double gain = next && model_decrease > 0.0 ? (at->cost - next->cost) / model_decrease : -1.0;
    if (gain > 1e-3) {
      const double change = at->cost - next->cost;
      auto fresh = problem.linearise(true);
      if (!fresh) {  // no Jacobian at the new point: keep the old one as the result
        problem.undo();
        break;
      }
      at = std::move(fresh);
      s.final_cost = at->cost;
      radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3)));
      decrease = 2.0;
      if (change <= o.function_tolerance * (at->cost + change)) break;
    } else {
      problem.undo();
      radius /= decrease;
      decrease *= 2.0;
      if (radius < 1e-32) break;
    }
  }
  return s;
}

}  // namespace radmatch
