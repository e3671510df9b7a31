// H5λ1λ2 (Kukelova, Heller, Bujnak, Pajdla, CVPR 2015, §3), in radmatch's conventions:
// image 1 has λ = λ1 (the paper's λ), image 2 has λ' = λ2, p2 ~ H p1 (the paper's x' ~ H x).
//
// 1. The third row of [p2]× H p1 = 0 (eq. 5) does not contain λ2 and is linear in
//    v1 = [h11 h12 h13 h21 h22 h23 λh13 λh23]: M1 v1 = 0 (eq. 6), M1 5×8, so
//    v1 = γ1 n1 + γ2 n2 + n3 (eq. 7) with an orthonormal basis of null(M1) from a QR of M1ᵀ.
//    (An echelon null basis would not do: its structural zeros make the 7×7 block below
//    singular.)
// 2. v7 = λ v3 and v8 = λ v6 give eqs. (8), (9) in γ1, γ2, λ.
// 3. Per point one more row of (4). The paper takes row 2 (eq. 10), or row 1 when x' is near
//    0; we take their combination −y'·row1 + x'·row2 = w'(x'(Hx)1 + y'(Hx)2) − r'²(Hx)3, which
//    together with row 3 is equivalent to rows 1 and 2 whenever r' ≠ 0, and has the same 13
//    monomials: it never needs the ε switch.
// 4. These 7 equations in v2 = [h31 h32 h33 λh33 λ'γ1 λγ1 γ1 | λ'γ2 λγ2 λ' λ γ2 1] are G-J
//    eliminated on the first 7 columns (M2, eq. 11): row k reads "pivot_k + f_k = 0" with f_k
//    linear in [λ'γ2 λγ2 λ' λ γ2 1] (eqs. 13–19), and (eq. 20)
//      E1 = λ f3 − f4,   E2 = λ' f7 − f5,   E3 = λ f7 − f6,
//    three cubics in λ, λ', γ2 with 5 solutions.
// 5. (20) is solved by an action matrix for multiplication by λ on the basis
//    B = {1, λ, γ2, λ', λ²}. The elimination template was derived for the actual coefficient
//    structure (eq. 12 and the vanishing m6,8, m6,10, m7,8, m7,10; random coefficients give a
//    wrong template) by scripts/h5l1l2_template.py, which verifies it exactly over Z_p against
//    Gröbner basis normal forms: 13 multiples of E1..E3 on 18 monomials — a 13×13 LU with 5
//    right-hand sides — then the 5×5 eigenproblem. (The paper's generator produced 16×21; this
//    one is smaller.) The eigenvectors are B at the solutions, giving λ, γ2, λ'.
// 6. Back substitution: γ1 = −f7, h31 = −f1, h32 = −f2, h33 = −f3, and v1 from (7).
#include "solvers/h5l1l2.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "solvers/h5l1l2_template.h"

namespace radmatch {
namespace {

namespace tpl = h5l1l2_template;

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Mat76 = Eigen::Matrix<double, 7, 6>;
using Row13 = Eigen::Matrix<double, 1, 13>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;

// Rank checks: a pivot this small relative to the largest means a degenerate sample.
constexpr double kPivotTol = 1e-12;
// Rounding noise in the imaginary part of a (nearly) double real root; larger is complex.
constexpr double kImagTol = 1e-10;

template <typename Diag>
bool well_pivoted(const Diag& d) {
  const auto a = d.cwiseAbs();
  return a.minCoeff() > kPivotTol * a.maxCoeff();
}

// Columns of the f_k in M2: [λ'γ2 λγ2 λ' λ γ2 1] → a b c d e g.
enum { kA = 0, kB_ = 1, kC = 2, kD = 3, kEe = 4, kG_ = 5 };

// Coefficients of E1..E3 in the monomial order of h5l1l2_template.h (f = f1..f7 as rows 0..6;
// f6 and f7 have no λ' terms: rows 6 and 7 of M2 come from (8), (9) alone).
void system20(const Mat76& f, double e1[10], double e2[8], double e3[6]) {
  const auto f3 = f.row(2), f4 = f.row(3), f5 = f.row(4), f6 = f.row(5), f7 = f.row(6);
  // E1 = λ f3 − f4: LLpG L²G LpG LLp LG L² Lp G L 1
  e1[0] = f3(kA);
  e1[1] = f3(kB_);
  e1[2] = -f4(kA);
  e1[3] = f3(kC);
  e1[4] = f3(kEe) - f4(kB_);
  e1[5] = f3(kD);
  e1[6] = -f4(kC);
  e1[7] = -f4(kEe);
  e1[8] = f3(kG_) - f4(kD);
  e1[9] = -f4(kG_);
  // E2 = λ' f7 − f5: LLpG LpG LLp LG Lp G L 1
  e2[0] = f7(kB_);
  e2[1] = f7(kEe) - f5(kA);
  e2[2] = f7(kD);
  e2[3] = -f5(kB_);
  e2[4] = f7(kG_) - f5(kC);
  e2[5] = -f5(kEe);
  e2[6] = -f5(kD);
  e2[7] = -f5(kG_);
  // E3 = λ f7 − f6: L²G LG L² G L 1
  e3[0] = f7(kB_);
  e3[1] = f7(kEe) - f6(kB_);
  e3[2] = f7(kD);
  e3[3] = -f6(kEe);
  e3[4] = f7(kG_) - f6(kD);
  e3[5] = -f6(kG_);
}

}  // namespace

int h5l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 5 || x2.size() < 5) return 0;

  // 1. M1ᵀ (8×5) and an orthonormal basis n1, n2, n3 of null(M1): the last columns of Q.
  Eigen::Matrix<double, 8, 5> M1t;
  for (int i = 0; i < 5; ++i) {
    const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
    const double r2 = x * x + y * y;
    M1t.col(i) << -yp * x, -yp * y, -yp, xp * x, xp * y, xp, -yp * r2, xp * r2;
    M1t.col(i) /= M1t.col(i).norm();  // row equilibration (also catches a point with x' = 0)
  }
  if (!M1t.allFinite()) return 0;
  const Eigen::HouseholderQR<Eigen::Matrix<double, 8, 5>> qr(M1t);
  if (!well_pivoted(qr.matrixQR().diagonal())) return 0;
  const Eigen::Matrix<double, 8, 8> Q = qr.householderQ();
  const Vec8 n1 = Q.col(5), n2 = Q.col(6), n3 = Q.col(7);

  // 2–3. The 7×13 matrix M2 on v2 = [h31 h32 h33 λh33 λ'γ1 λγ1 γ1 λ'γ2 λγ2 λ' λ γ2 1].
  Eigen::Matrix<double, 7, 13> M2;
  for (int i = 0; i < 5; ++i) {
    const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
    const double r2 = x * x + y * y, rp2 = xp * xp + yp * yp;
    Vec8 u;  // x'(Hx)1 + y'(Hx)2 = u · v1
    u << xp * x, xp * y, xp, yp * x, yp * y, yp, xp * r2, yp * r2;
    const double s1 = u.dot(n1), s2 = u.dot(n2), s3 = u.dot(n3);
    Row13 row;
    row << -rp2 * x, -rp2 * y, -rp2, -rp2 * r2, rp2 * s1, 0.0, s1, rp2 * s2, 0.0, rp2 * s3, 0.0, s2, s3;
    M2.row(i) = row / row.norm();
  }
  // (8): v7 − λv3 = 0 and (9): v8 − λv6 = 0 (0-based entries 6, 2 and 7, 5 of v1).
  const int ia[2] = {6, 7}, ib[2] = {2, 5};
  for (int j = 0; j < 2; ++j) {
    const int a = ia[j], b = ib[j];
    Row13 row;
    row << 0, 0, 0, 0, 0, -n1(b), n1(a), 0.0, -n2(b), 0.0, -n3(b), n2(a), n3(a);
    M2.row(5 + j) = row / row.norm();
  }
  if (!M2.allFinite()) return 0;

  // 4. G-J on the first 7 columns: [I | f], f = M2(:, 0:7)⁻¹ M2(:, 7:13).
  const Eigen::PartialPivLU<Mat7> lu7(M2.leftCols<7>());
  if (!well_pivoted(lu7.matrixLU().diagonal())) return 0;
  const Mat76 f = lu7.solve(M2.rightCols<6>());
  double coeff0[10], coeff1[8], coeff2[6];
  system20(f, coeff0, coeff1, coeff2);
  const double* coeffs[3] = {coeff0, coeff1, coeff2};

  // 5. The template (h5l1l2_template.h), its square block solved against the basis columns.
  Eigen::Matrix<double, tpl::kRows, tpl::kCols> T = Eigen::Matrix<double, tpl::kRows, tpl::kCols>::Zero();
  for (const auto& e : tpl::kEntries) T(e.row, e.col) = coeffs[e.eq][e.coeff];
  if (!T.allFinite()) return 0;
  const Eigen::PartialPivLU<Eigen::Matrix<double, tpl::kRows, tpl::kRows>> lu(T.leftCols<tpl::kRows>());
  if (!well_pivoted(lu.matrixLU().diagonal())) return 0;
  const Eigen::Matrix<double, tpl::kRows, tpl::kB> X = lu.solve(T.rightCols<tpl::kB>());

  // Action matrix: λ·B = A B on the solutions; row i from kAction (B itself or an R row,
  // whose eliminated form is R_j + X(kE + j, :)·B = 0).
  Eigen::Matrix<double, tpl::kB, tpl::kB> A = Eigen::Matrix<double, tpl::kB, tpl::kB>::Zero();
  for (int i = 0; i < tpl::kB; ++i) {
    const int j = tpl::kAction[i];
    if (j >= 0)
      A(i, j) = 1.0;
    else
      A.row(i) = -X.row(tpl::kE + ~j);
  }
  if (!A.allFinite()) return 0;
  const Eigen::EigenSolver<Eigen::Matrix<double, tpl::kB, tpl::kB>> es(A, true);
  if (es.info() != Eigen::Success) return 0;
  const auto& ev = es.eigenvalues();
  const Eigen::Matrix<double, tpl::kB, tpl::kB> V = es.pseudoEigenvectors();

  // 6. Back substitution for each real solution.
  for (int k = 0; k < tpl::kB; ++k) {
    const double re = ev(k).real(), im = ev(k).imag();
    // Conjugate pairs are stored imag > 0 first; a numerically double real root may appear as
    // a pair with a tiny imaginary part: take it once, by its real part.
    if (im < 0.0 || im > kImagTol * std::max(1.0, std::abs(re))) continue;
    const auto v = V.col(k);  // B = (1, λ, γ2, λ', λ²) up to scale
    if (!(std::abs(v(tpl::kOne)) > 1e-12 * v.cwiseAbs().maxCoeff())) continue;  // at infinity
    const double l1 = re;
    const double g2 = v(tpl::kG) / v(tpl::kOne);
    const double l2 = v(tpl::kLp) / v(tpl::kOne);
    Vec6 m;  // [λ'γ2 λγ2 λ' λ γ2 1]
    m << l2 * g2, l1 * g2, l2, l1, g2, 1.0;
    const double g1 = -f.row(6).dot(m);
    const Vec8 v1 = g1 * n1 + g2 * n2 + n3;
    Eigen::Matrix3d H;
    H << v1(0), v1(1), v1(2), v1(3), v1(4), v1(5), -f.row(0).dot(m), -f.row(1).dot(m), -f.row(2).dot(m);
    const double norm = H.norm();
    if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(l1) || !std::isfinite(l2)) continue;
    TwoViewModel model;
    model.M = H / norm;
    model.lambda1 = l1;
    model.lambda2 = l2;
    models->push_back(model);
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
