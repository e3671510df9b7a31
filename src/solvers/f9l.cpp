// F9λ (Fitzgibbon 2001, Algorithm 1 and Appendix A).
//
// The design matrices. f = F row-major and radmatch's p2ᵀ F p1 = 0 with x = image 1 and
// x' = image 2, r = |x|, r' = |x'|: the coefficient of F_ij is p2_i p1_j, so a row of
//   D1 is [x'x x'y x' y'x y'y y' x y 1],
//   D2 is [0 0 x'r² 0 0 y'r² xr'² yr'² r²+r'²]   (§4, as printed),
//   D3 is [0 … 0 r²r'²].
// D2 touches only J = {f3, f6, f7, f8, f9} (0-based 2, 5, 6, 7, 8) and D3 only f9, so only the
// 9×6 matrix K = [D2(:, J) | D3(:, 9)] is stored.
//
// Appendix A: with the extra unknown u = λ f9 (the only entry of λf that D3 sees) the QEP is
// the 10×10 pencil on v = (f, u)
//   −D1 f = λ (D2 f + d3 u),   u = λ f9,
// and with μ = 1/λ the standard eigenproblem C v = μ v, C = [[−D1⁻¹D2, −D1⁻¹d3], [e9ᵀ, 0]].
// The columns of C for f1, f2, f4, f5 are zero (D2 and D3 have nothing there): four
// eigenvalues μ = 0, i.e. λ = ∞ — the four solutions Fitzgibbon found "imaginary". We deflate
// them exactly: the six coordinates y = (f3, f6, f7, f8, f9, u) satisfy C_yy y = μ y with
//   C_yy = [ −G(J, :) ; e5ᵀ ],   G = D1⁻¹ K (9×6),
// and the whole f follows as f = −G y / μ. So det(D1 + λD2 + λ²D3) has degree ≤ 6 and there
// are at most 6 finite solutions, all found by one 6×6 real eigenproblem. μ = 1/λ keeps small
// |λ| (weak distortion) well conditioned: a large μ has a small relative error.
//
// λ = 0 exactly (pinhole data) makes D1 singular. Then we shift: λ = λ0 + λ̃ turns the QEP into
// (D1 + λ0D2 + λ0²D3) + λ̃ (D2 + 2λ0D3) + λ̃² D3, the same structure, and we retry.
//
// More than 9 points: premultiplying by D1ᵀ gives 9×9 D's with the same column structure
// (Appendix A), so the same code runs on D1ᵀD1 and D1ᵀK.
#include "solvers/f9l.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "geometry/matrix3.h"

namespace radmatch {
namespace {

using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat96 = Eigen::Matrix<double, 9, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Row9 = Eigen::Matrix<double, 1, 9>;
using Row6 = Eigen::Matrix<double, 1, 6>;

constexpr int kJ[5] = {2, 5, 6, 7, 8};  // the entries of f that D2 touches
constexpr double kMaxAbsLambda = 10.0;  // Fitzgibbon §6: discard |λ| > 10
// Rounding noise in the imaginary part of a (nearly) double real root; larger is complex.
constexpr double kImagTol = 1e-10;
// Partial-pivoting LU: a pivot this small relative to the largest means D1 is singular.
constexpr double kPivotTol = 1e-11;

// One correspondence's rows of D1 and K (= [D2(:, J) | D3(:, 9)]).
void design_rows(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Row9* d1, Row6* k) {
  const double x = a.x(), y = a.y(), xp = b.x(), yp = b.y();
  const double r2 = a.squaredNorm(), rp2 = b.squaredNorm();
  *d1 << xp * x, xp * y, xp, yp * x, yp * y, yp, x, y, 1.0;
  *k << xp * r2, yp * r2, x * rp2, y * rp2, r2 + rp2, r2 * rp2;
}

// Rank 2 (zero the smallest singular value) and unit Frobenius norm; false if degenerate.
bool rank2_unit(const Eigen::Matrix<double, 9, 1>& f, Eigen::Matrix3d* F) {
  const auto unit = unit_rank_two(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(f.data()));
  if (unit) *F = *unit;
  return unit.has_value();
}

// Solves (A1 + λA2 + λ²A3) f = 0 around λ0 (A1, K already shifted). Returns false if A1 is
// singular (so the caller may try another shift); otherwise appends the solutions.
bool solve_shifted(const Mat9& A1, const Mat96& K, double lambda0, std::vector<TwoViewModel>* models) {
  const Eigen::PartialPivLU<Mat9> lu(A1);
  const auto diag = lu.matrixLU().diagonal().cwiseAbs();
  if (!(diag.minCoeff() > kPivotTol * diag.maxCoeff())) return false;
  const Mat96 G = lu.solve(K);
  if (!G.allFinite()) return false;

  Mat6 C = Mat6::Zero();
  for (int i = 0; i < 5; ++i) C.row(i) = -G.row(kJ[i]);
  C(5, 4) = 1.0;  // u = λ f9  ⇔  μ u = f9

  const Eigen::EigenSolver<Mat6> es(C, true);
  if (es.info() != Eigen::Success) return true;  // no solutions, but not a singular D1
  const auto& mu = es.eigenvalues();
  const Mat6 V = es.pseudoEigenvectors();  // column i: the eigenvector's real part
  for (int i = 0; i < 6; ++i) {
    const double re = mu(i).real(), im = mu(i).imag();
    // A conjugate pair is stored imag > 0 first; a numerically double real root may show up
    // as a pair with a tiny imaginary part: take it once, by its real part.
    if (im < 0.0 || im > kImagTol * std::abs(re)) continue;
    if (!(std::abs(re) > 0.0)) continue;  // λ = ∞
    const double lambda = lambda0 + 1.0 / re;
    if (!(std::abs(lambda) <= kMaxAbsLambda)) continue;
    const Eigen::Matrix<double, 9, 1> f = G * V.col(i);  // ∝ −G y / μ
    TwoViewModel m;
    if (!rank2_unit(f, &m.M)) continue;
    m.lambda1 = m.lambda2 = lambda;
    models->push_back(m);
  }
  return true;
}

}  // namespace

int f9l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models) {
  models->clear();
  const size_t n = x1.size();
  if (n < 9 || x2.size() != n) return 0;

  Mat9 D1;
  Mat96 K;
  if (n == 9) {
    for (int i = 0; i < 9; ++i) {
      Row9 d1;
      Row6 k;
      design_rows(x1[i], x2[i], &d1, &k);
      D1.row(i) = d1;
      K.row(i) = k;
    }
  } else {  // least squares: D1ᵀD1 and D1ᵀK
    D1.setZero();
    K.setZero();
    for (size_t i = 0; i < n; ++i) {
      Row9 d1;
      Row6 k;
      design_rows(x1[i], x2[i], &d1, &k);
      D1.noalias() += d1.transpose() * d1;
      K.noalias() += d1.transpose() * k;
    }
  }
  if (!D1.allFinite() || !K.allFinite()) return 0;

  // λ0 = 0 first; if D1 is singular (λ = 0 solves it, or the sample is degenerate), shift.
  // When every shift is singular, det(D1 + λD2 + λ²D3) ≡ 0: a degenerate sample, no answer.
  for (const double lambda0 : {0.0, -0.3, 0.2}) {
    Mat9 A1 = D1;
    Mat96 Ks = K;
    if (lambda0 != 0.0) {
      // A1 = D1 + λ0 D2 + λ0² D3; A2 = D2 + 2λ0 D3 (column f9 of K); A3 = D3.
      for (int j = 0; j < 5; ++j) A1.col(kJ[j]) += lambda0 * K.col(j);
      A1.col(8) += lambda0 * lambda0 * K.col(5);
      Ks.col(4) += 2.0 * lambda0 * K.col(5);
    }
    if (solve_shifted(A1, Ks, lambda0, models)) break;
    models->clear();
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
