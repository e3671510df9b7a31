// The 7-point algorithm (Hartley & Zisserman §11.1.2).
//
// Each correspondence gives one row (p2 ⊗ p1)ᵀ f = 0 of a 7×9 system in f = vec_rows(F). Its
// null space is 2-dimensional: a basis F1, F2 comes from Gauss–Jordan elimination with
// complete pivoting (solvers/null_space.h), which also detects rank < 7. The rank-2
// constraint det(a F1 + b F2) = 0 is a homogeneous cubic in (a, b); we dehomogenise on the
// side whose leading coefficient is larger (|det F1| vs |det F2|) so the cubic never loses its
// leading term, solve it in closed form and polish by Newton steps.
#include "solvers/f7.h"

#include <Eigen/Dense>
#include <cmath>

#include "solvers/algebra/null_space.h"
#include "solvers/algebra/polynomial.h"

namespace radmatch {
namespace {

// Rank test on the elimination pivots: rows of A have norms in [1, ~3] (normalised points).
constexpr double kRankTol = 1e-10;

double det3(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return a.dot(b.cross(c));
}

}  // namespace

int f7(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 7 || x2.size() < 7) return 0;

  // One row (p2 ⊗ p1)ᵀ per correspondence (F row-major).
  Eigen::Matrix<double, 7, 9> A;
  for (int i = 0; i < 7; ++i) {
    const double u = x1[i].x(), v = x1[i].y(), s = x2[i].x(), t = x2[i].y();
    A.row(i) << s * u, s * v, s, t * u, t * v, t, u, v, 1.0;
  }
  Eigen::Matrix<double, 9, 2> N;
  if (!linalg::null_space<7, 9>(A, &N, kRankTol)) return 0;  // rank < 7, or NaN input
  const Eigen::Matrix3d F1 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(N.col(0).data());
  const Eigen::Matrix3d F2 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(N.col(1).data());

  // det(a F1 + b F2) = k3 a³ + k2 a² b + k1 a b² + k0 b³, expanded by columns (multilinearity).
  const Eigen::Vector3d u0 = F1.col(0), u1 = F1.col(1), u2 = F1.col(2);
  const Eigen::Vector3d v0 = F2.col(0), v1 = F2.col(1), v2 = F2.col(2);
  const double k3 = det3(u0, u1, u2);
  const double k2 = det3(v0, u1, u2) + det3(u0, v1, u2) + det3(u0, u1, v2);
  const double k1 = det3(u0, v1, v2) + det3(v0, u1, v2) + det3(v0, v1, u2);
  const double k0 = det3(v0, v1, v2);

  double roots[3];
  const bool in_a = std::abs(k3) >= std::abs(k0);
  const int n = in_a ? poly::solve_cubic(k3, k2, k1, k0, roots) : poly::solve_cubic(k0, k1, k2, k3, roots);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d F = in_a ? Eigen::Matrix3d(roots[i] * F1 + F2) : Eigen::Matrix3d(F1 + roots[i] * F2);
    const double norm = F.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    F /= norm;
    if (!F.allFinite()) continue;
    models->push_back({F, 0.0, 0.0});
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
