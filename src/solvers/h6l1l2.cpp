// H6λ1λ2 (Kukelova et al. 2015, §4), in radmatch's convention p2 ~ H p1 — the paper's
// α f_u(x', λ') = H f_u(x, λ) (eq. 3) with x, λ in image 1 and x', λ' in image 2, so λ = λ1,
// λ' = λ2 and no transposition is needed.
//
// Step 1 (eq. 5). Writing p1 = (x, y, w), w = 1 + λ r², r² = x² + y², and p2 = (x', y', w'), the
// third row of [p2]× H p1 = 0 is  x'(h2·p1) − y'(h1·p1) = 0 : w' drops out, and the equation
// is linear in v1 = (h11, h12, h13, h21, h22, h23, λh13, λh23) with coefficients
//   (−y'x, −y'y, −y', x'x, x'y, x', −y'r², x'r²).
// Six points give a 6×8 system with a 2-dimensional null space, v1 = a n1 + b n2 (the paper
// sets b = 1; we keep (a, b) homogeneous and dehomogenise on the better-conditioned side).
//
// Step 2 (eqs. 21–23). v7 = λ v3 and v8 = λ v6 have a common λ iff det [v3 v7; v6 v8] = 0, a
// homogeneous quadratic in (a, b): up to 2 real roots. Then λ is the least-squares solution
// of the two, λ = (v3 v7 + v6 v8) / (v3² + v6²).
//
// Step 3 (eq. 10). With h1, h2 and λ known, the first two rows of [p2]× H p1 = 0,
//   (a) y'(h3·p1) − (1 + λ' r'²)(h2·p1) = 0,   (b) (1 + λ' r'²)(h1·p1) − x'(h3·p1) = 0,
// are linear in (h31, h32, h33, λ'). The paper solves the six equations (b) by SVD and warns
// that (b) degrades when x' ≈ 0 (then (a) should be used); we use all twelve in one least-
// squares solve (QR by Givens rotations), which needs no such switch and is exact on noise-free data.
#include "solvers/h6l1l2.h"

#include <Eigen/Dense>
#include <cmath>

#include "solvers/algebra/givens.h"
#include "solvers/algebra/null_space.h"
#include "solvers/algebra/polynomial.h"

namespace radmatch {
namespace {

constexpr double kRankTol = 1e-10;      // relative pivot of the 6×8 elimination
constexpr double kLambdaDenTol = 1e-10;  // v3² + v6² relative to |v1|²: λ undetermined below
constexpr double kLinearTol = 1e-10;    // relative diagonal of the 12×4 QR

}  // namespace

int h6l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 6 || x2.size() < 6) return 0;

  double r2[6], rp2[6];
  Eigen::Matrix<double, 6, 8> M1;
  for (int i = 0; i < 6; ++i) {
    const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
    r2[i] = x * x + y * y;
    rp2[i] = xp * xp + yp * yp;
    M1.row(i) << -yp * x, -yp * y, -yp, xp * x, xp * y, xp, -yp * r2[i], xp * r2[i];
  }
  Eigen::Matrix<double, 8, 2> N;
  if (!linalg::null_space<6, 8>(M1, &N, kRankTol)) return 0;  // rank < 6 (repeated points, NaN)
  const Eigen::Matrix<double, 8, 1> n1 = N.col(0), n2 = N.col(1);

  // det [v3 v7; v6 v8] = v3 v8 − v6 v7 = qa a² + qab a b + qb b²  (0-based: v3 → 2, v6 → 5, …).
  const double qa = n1(2) * n1(7) - n1(5) * n1(6);
  const double qab = n1(2) * n2(7) + n2(2) * n1(7) - n1(5) * n2(6) - n2(5) * n1(6);
  const double qb = n2(2) * n2(7) - n2(5) * n2(6);
  double roots[2];
  const bool in_a = std::abs(qa) >= std::abs(qb);
  const int n_roots = in_a ? poly::solve_quadratic(qa, qab, qb, roots) : poly::solve_quadratic(qb, qab, qa, roots);

  for (int k = 0; k < n_roots; ++k) {
    Eigen::Matrix<double, 8, 1> v = in_a ? Eigen::Matrix<double, 8, 1>(roots[k] * n1 + n2)
                                         : Eigen::Matrix<double, 8, 1>(n1 + roots[k] * n2);
    const double vn = v.norm();
    if (!(vn > 0.0) || !std::isfinite(vn)) continue;
    v /= vn;
    const double den = v(2) * v(2) + v(5) * v(5);
    if (!(den > kLambdaDenTol)) continue;  // h13 = h23 = 0: λ1 is not determined by step 1
    const double lambda1 = (v(2) * v(6) + v(5) * v(7)) / den;
    const Eigen::Vector3d h1(v(0), v(1), v(2)), h2(v(3), v(4), v(5));

    // Step 3: 12 equations in (h31, h32, h33, λ2), folded into [R | Qᵀb] by Givens rotations.
    Eigen::Matrix<double, 4, 5> R = Eigen::Matrix<double, 4, 5>::Zero();
    for (int i = 0; i < 6; ++i) {
      const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
      const Eigen::Vector3d p1(x, y, 1.0 + lambda1 * r2[i]);
      const double a1 = h1.dot(p1), a2 = h2.dot(p1);
      // (a) y'(h3·p1) − λ' r'² (h2·p1) = h2·p1
      linalg::givens_fold<4, 5>(R, {yp * p1(0), yp * p1(1), yp * p1(2), -rp2[i] * a2, a2});
      // (b) −x'(h3·p1) + λ' r'² (h1·p1) = −h1·p1
      linalg::givens_fold<4, 5>(R, {-xp * p1(0), -xp * p1(1), -xp * p1(2), rp2[i] * a1, -a1});
    }
    const auto diag = R.leftCols<4>().diagonal().cwiseAbs();
    if (!(diag.minCoeff() > kLinearTol * diag.maxCoeff())) continue;
    const Eigen::Vector4d s = R.leftCols<4>().triangularView<Eigen::Upper>().solve(R.col(4));

    Eigen::Matrix3d H;
    H.row(0) = h1.transpose();
    H.row(1) = h2.transpose();
    H.row(2) = s.head<3>().transpose();
    const double lambda2 = s(3);
    const double norm = H.norm();
    if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(lambda1) || !std::isfinite(lambda2)) continue;
    H /= norm;
    if (!H.allFinite()) continue;
    models->push_back({H, lambda1, lambda2});
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
