// Newton polish of the roots an action matrix gives: its eigenpairs carry the conditioning of the
// elimination template, the polynomial system itself usually much less, so a few Newton steps on
// the system restore the digits lost (and tell spurious seeds from roots).
#pragma once

#include <Eigen/Dense>
#include <climits>
#include <cmath>
#include <limits>

namespace radmatch::algebra {

struct NewtonOptions {
  int max_steps = 10;
  // Stop after a step with max |dx| ≤ step_tol·(1 + max |x|): with quadratic convergence the
  // next step would be below rounding. ≤ 0: never.
  double step_tol = 0.0;
  // Stop (before stepping) once the relative residual is below this.
  double residual_tol = 0.0;
  // Give up once hopeless_after steps are done and the residual is still above hopeless_residual.
  int hopeless_after = INT_MAX;
  double hopeless_residual = std::numeric_limits<double>::infinity();
  // Diverged: some |x_i| above this.
  double max_abs = std::numeric_limits<double>::infinity();
  // A non-finite step fails (+inf); otherwise it ends the iteration at the current x.
  bool fail_on_bad_step = true;
  // Gauss–Newton steps from the normal equations JᵀJ dx = Jᵀr (Cholesky) instead of a pivoted QR
  // of J: a few times cheaper for a tall J, and the squared condition number only slows the last
  // digits' convergence on a consistent system (the residual, not the step, sets the accuracy).
  bool normal_equations = false;
};

// Newton's method (M = N) or Gauss–Newton (M > N, least squares by column-pivoted QR, or the
// normal equations) on a system of M equations in N unknowns from *x. system(x, &r, &J) writes
// the residuals r and, if J is not null, their Jacobian, and returns the relative residual
// (0 = exact; the caller decides what counts as a root). Returns the relative residual at the final x, or +inf if the iteration
// broke down (diverged, non-finite x).
template <int M, int N, class System>
double newton_polish(System&& system, Eigen::Matrix<double, N, 1>* x, const NewtonOptions& opt) {
  static_assert(M >= N, "at least as many equations as unknowns");
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Matrix<double, M, 1> r;
  Eigen::Matrix<double, M, N> J;
  double rel = system(*x, &r, &J);
  for (int it = 0;; ++it) {
    if (it == opt.max_steps || rel < opt.residual_tol || (it >= opt.hopeless_after && rel > opt.hopeless_residual))
      return rel;
    Eigen::Matrix<double, N, 1> dx;
    if constexpr (M == N)
      dx = J.partialPivLu().solve(r);
    else if (opt.normal_equations) {
      const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(J.transpose().lazyProduct(J));
      if (llt.info() == Eigen::Success)
        dx = llt.solve(J.transpose().lazyProduct(r).eval());
      else
        dx.setConstant(std::numeric_limits<double>::quiet_NaN());  // JᵀJ not positive definite
    } else
      dx = J.colPivHouseholderQr().solve(r);
    if (!dx.allFinite()) return opt.fail_on_bad_step ? kInf : rel;
    *x -= dx;
    if (!x->allFinite() || x->cwiseAbs().maxCoeff() > opt.max_abs) return kInf;
    const bool converged =
        opt.step_tol > 0.0 && dx.cwiseAbs().maxCoeff() <= opt.step_tol * (1.0 + x->cwiseAbs().maxCoeff());
    rel = system(*x, &r, converged ? nullptr : &J);
    if (converged) return rel;
  }
}

// One Newton step x ← x − J⁻¹F on three equations, by Cramer's rule with the cofactors
// (J⁻¹ = adj(J)/det J), taken only if it is finite and small: |dx| ≤ max_rel_step (1 + |x|). A
// nearly singular Jacobian could otherwise throw a spurious, ill-conditioned root anywhere.
// Returns whether the step was taken.
inline bool guarded_newton_step(const Eigen::Vector3d& F, const Eigen::Matrix3d& J, double max_rel_step,
                                Eigen::Vector3d* x) {
  const Eigen::Vector3d c0 = J.row(1).cross(J.row(2)), c1 = J.row(2).cross(J.row(0)),
                        c2 = J.row(0).cross(J.row(1));
  const double det = J.row(0).dot(c0);
  const Eigen::Vector3d step = -(c0 * F(0) + c1 * F(1) + c2 * F(2)) / det;
  const double norm_x = std::sqrt((*x)(0) * (*x)(0) + (*x)(1) * (*x)(1) + (*x)(2) * (*x)(2));
  if (!step.allFinite() || !(step.norm() <= max_rel_step * (1.0 + norm_x))) return false;
  *x += step;
  return true;
}

}  // namespace radmatch::algebra
