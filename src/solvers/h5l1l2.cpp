// H5λ1λ2 (Kukelova, Heller, Bujnak, Pajdla, CVPR 2015, §3), in radmatch's conventions:
// image 1 has λ = λ1 (the paper's λ), image 2 has λ' = λ2, p2 ~ H p1 (the paper's x' ~ H x).
//
// 1. The third row of [p2]× H p1 = 0 (eq. 5) does not contain λ2 and is linear in
//    v1 = [h11 h12 h13 h21 h22 h23 λh13 λh23]: M1 v1 = 0 (eq. 6), M1 5×8, so
//    v1 = γ1 n1 + γ2 n2 + n3 (eq. 7) with an orthonormal basis of null(M1) from a Householder
//    QR of M1ᵀ. (An echelon null basis would not do: its structural zeros make the 7×7 block
//    below singular.)
// 2. v7 = λ v3 and v8 = λ v6 give eqs. (8), (9) in γ1, γ2, λ.
// 3. Per point one more row of (4). The paper takes row 2 (eq. 10), or row 1 when x' is near
//    0; we take their combination −y'·row1 + x'·row2 = w'(x'(Hx)1 + y'(Hx)2) − r'²(Hx)3, which
//    together with row 3 is equivalent to rows 1 and 2 whenever r' ≠ 0, and has the same 13
//    monomials: it never needs the ε switch.
// 4. These 7 equations in v2 = [h31 h32 h33 λh33 λ'γ1 λγ1 γ1 | λ'γ2 λγ2 λ' λ γ2 1] are G-J
//    eliminated on the first 7 columns (M2, eq. 11; block triangular, so a 2×2 and a 5×5
//    elimination): row k reads "pivot_k + f_k = 0" with f_k linear in [λ'γ2 λγ2 λ' λ γ2 1]
//    (eqs. 13–19), and (eq. 20)
//      E1 = λ f3 − f4,   E2 = λ' f7 − f5,   E3 = λ f7 − f6,
//    three cubics in λ, λ', γ2 with 5 solutions.
// 5. (20) is solved by an action matrix for multiplication by λ on the basis
//    B = {1, λ, γ2, λ', λ²}. The elimination template was derived for the actual coefficient
//    structure (eq. 12 and the vanishing m6,8, m6,10, m7,8, m7,10; random coefficients give a
//    wrong template) by scripts/h5l1l2_template.py, which verifies it exactly over Z_p against
//    Gröbner basis normal forms: 13 multiples of E1..E3 on 18 monomials — a 13×13 elimination
//    with 5 right-hand sides (the paper's generator produced 16×21; this one is smaller).
// 6. The 5×5 eigenproblem. Two rows of the action matrix are trivial (λ·1 = λ, λ·λ = λ²), so
//    its characteristic polynomial is a monic quintic in closed form; its real roots are found
//    in the monotonic intervals between the roots of its derivatives (Laguerre's method,
//    safeguarded by bisection). The eigenvector (1, λ, γ2, λ', λ²) follows from the other
//    three rows; one Newton step on (20) restores any digits lost there.
// 7. Back substitution: γ1 = −f7, h31 = −f1, h32 = −f2, h33 = −f3, and v1 from (7).
#include "solvers/h5l1l2.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "solvers/algebra/action_matrix.h"
#include "solvers/algebra/elimination_template.h"
#include "solvers/algebra/gaussian_elimination.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/algebra/null_space.h"
#include "solvers/algebra/real_roots.h"
#include "solvers/h5l1l2_template.h"

namespace radmatch {
namespace {

namespace tpl = h5l1l2_template;

using Mat76 = Eigen::Matrix<double, 7, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;

// Rank checks: a pivot this small relative to the largest means a degenerate sample.
constexpr double kPivotTol = 1e-12;

// Columns of the f_k in M2: [λ'γ2 λγ2 λ' λ γ2 1] → a b c d e g.
enum { kA = 0, kB_ = 1, kC = 2, kD = 3, kEe = 4, kG_ = 5 };

// The coefficient order system20 writes, as exponents of (λ, λ', γ2); it must be the one the
// generated template reads (checked at compile time below).
constexpr unsigned char kOrder[3][10][3] = {
    {{1, 1, 1}, {2, 0, 1}, {0, 1, 1}, {1, 1, 0}, {1, 0, 1}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 0}},
    {{1, 1, 1}, {0, 1, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 0}},
    {{2, 0, 1}, {1, 0, 1}, {2, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 0}}};
constexpr bool same_order() {
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 10; ++j)
      for (int v = 0; v < 3; ++v)
        if (kOrder[k][j][v] != tpl::kMonomials[k][j][v]) return false;
  return tpl::kSupport[0] == 10 && tpl::kSupport[1] == 8 && tpl::kSupport[2] == 6;
}
static_assert(same_order(), "h5l1l2_template.h was generated for another coefficient order");

// Coefficients of E1..E3 in that order (f = f1..f7 as rows 0..6; f6 and f7 have no λ' terms:
// rows 6 and 7 of M2 come from (8), (9) alone).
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

using Template = Eigen::Matrix<double, tpl::kRows, tpl::kCols, Eigen::RowMajor>;
using RowB = Eigen::Matrix<double, 1, tpl::kB>;

// The basis is B = (1, λ, γ2, λ', λ²) and λ·1 = λ, λ·λ = λ² are basis monomials: the code
// below (the quintic and the eigenvector) relies on that layout of the generated template.
static_assert(tpl::kB == 5 && tpl::kR == 3);
static_assert(tpl::kAction[tpl::kOne] == tpl::kL && tpl::kAction[tpl::kL] == tpl::kL2);
static_assert(tpl::kAction[tpl::kG] < 0 && tpl::kAction[tpl::kLp] < 0 && tpl::kAction[tpl::kL2] < 0);

// The eigenvalues of the action matrix: with λ·γ2 = a·B, λ·λ' = b·B, λ³ = c·B and
// B = (1, λ, γ2, λ', λ²), eliminating γ2 and λ' from the first two (a 2×2 linear system in
// them, determinant D(t)) turns the third into det(tI − A) = 0, a monic quintic:
//   p(t) = (t³ − c_λ² t² − c_λ t − c_1) D(t) − c_γ2 G(t) − c_λ' P(t),
//   D = (t − a_γ2)(t − b_λ') − a_λ' b_γ2,  G = α(t)(t − b_λ') + a_λ' β(t),
//   P = (t − a_γ2)β(t) + b_γ2 α(t),  α = a_1 + a_λ t + a_λ² t², β likewise from b.
// Its real roots are the λ1 of the real solutions.
int action_eigenvalues(const RowB& a, const RowB& b, const RowB& c, double* roots) {
  using namespace tpl;
  const double al[3] = {a(kOne), a(kL), a(kL2)}, be[3] = {b(kOne), b(kL), b(kL2)};
  const double D[3] = {a(kG) * b(kLp) - a(kLp) * b(kG), -(a(kG) + b(kLp)), 1.0};
  // G(t) and P(t), degree 3.
  double Gp[4], Pp[4];
  for (int i = 0; i < 4; ++i) Gp[i] = Pp[i] = 0.0;
  for (int i = 0; i < 3; ++i) {
    Gp[i + 1] += al[i];
    Gp[i] += -b(kLp) * al[i] + a(kLp) * be[i];
    Pp[i + 1] += be[i];
    Pp[i] += -a(kG) * be[i] + b(kG) * al[i];
  }
  const double cubic[4] = {-c(kOne), -c(kL), -c(kL2), 1.0};
  double p[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) p[i + j] += cubic[i] * D[j];
  for (int i = 0; i < 4; ++i) p[i] -= c(kG) * Gp[i] + c(kLp) * Pp[i];
  // Fujiwara's bound on the roots of a monic polynomial, |t| < 2 max |p_{n−k}|^(1/k), with
  // (|p0|/2)^(1/5) replaced by the cheaper upper bound max(1, (|p0|/2)^(1/4)).
  const double q0 = 0.5 * std::abs(p[0]);
  double bound = std::max({std::abs(p[4]), std::sqrt(std::abs(p[3])), std::cbrt(std::abs(p[2])),
                           std::sqrt(std::sqrt(std::abs(p[1]))), q0 > 1.0 ? std::sqrt(std::sqrt(q0)) : 1.0});
  bound = 2.0 * bound * (1.0 + 1e-12);
  if (!std::isfinite(bound)) return 0;
  return poly::real_roots_in<5>(p, bound, roots);
}

// γ2 and λ' at an eigenvalue t: the eigenvector equations (A − tI)B = 0 for the rows of γ2, λ'
// and λ², three linear equations in (γ2, λ'), consistent at an eigenvalue; we solve the pair
// with the largest determinant. False if all are singular (the eigenvector has no finite γ2, λ').
bool action_eigenvector(const RowB& a, const RowB& b, const RowB& c, double t, double* g2, double* l2) {
  using namespace tpl;
  const double t2 = t * t;
  // Rows M [γ2 λ']ᵀ = r.
  const double M[3][2] = {{a(kG) - t, a(kLp)}, {b(kG), b(kLp) - t}, {c(kG), c(kLp)}};
  const double r[3] = {-(a(kOne) + a(kL) * t + a(kL2) * t2), -(b(kOne) + b(kL) * t + b(kL2) * t2),
                       t * t2 - (c(kOne) + c(kL) * t + c(kL2) * t2)};
  int bi = 0, bj = 1;
  double best = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      const double det = M[i][0] * M[j][1] - M[i][1] * M[j][0];
      const double scale = (std::abs(M[i][0]) + std::abs(M[i][1])) * (std::abs(M[j][0]) + std::abs(M[j][1]));
      if (scale > 0.0 && std::abs(det) / scale > best) best = std::abs(det) / scale, bi = i, bj = j;
    }
  if (!(best > 1e-12)) return false;
  const double det = M[bi][0] * M[bj][1] - M[bi][1] * M[bj][0];
  *g2 = (r[bi] * M[bj][1] - M[bi][1] * r[bj]) / det;
  *l2 = (M[bi][0] * r[bj] - r[bi] * M[bj][0]) / det;
  return std::isfinite(*g2) && std::isfinite(*l2);
}

// One Newton step on (20) from the action-matrix solution: the eigenvector read-out (γ2, λ'
// from a 2×2 system at the root) can lose digits that the polynomial system itself does not.
// (20) is evaluated through the f_k: F_k = f_k·[λ'γ2 λγ2 λ' λ γ2 1] and its gradient, then
// E1 = λF3 − F4, E2 = λ'F7 − F5, E3 = λF7 − F6. The step is taken only if it is small,
// |step| ≤ 1e-3 (1 + |(λ, λ', γ2)|) (algebra::guarded_newton_step).
void polish20(const Mat76& f, double* l1, double* l2, double* g2) {
  const double L = *l1, Lp = *l2, G = *g2;
  double F[7], dF[7][3];  // value and ∂/∂(λ, λ', γ2)
  for (int k = 2; k < 7; ++k) {
    const auto r = f.row(k);
    F[k] = r(kA) * Lp * G + r(kB_) * L * G + r(kC) * Lp + r(kD) * L + r(kEe) * G + r(kG_);
    dF[k][0] = r(kB_) * G + r(kD);
    dF[k][1] = r(kA) * G + r(kC);
    dF[k][2] = r(kA) * Lp + r(kB_) * L + r(kEe);
  }
  const Eigen::Vector3d E(L * F[2] - F[3], Lp * F[6] - F[4], L * F[6] - F[5]);
  Eigen::Matrix3d J;
  for (int v = 0; v < 3; ++v) {
    J(0, v) = L * dF[2][v] - dF[3][v];
    J(1, v) = Lp * dF[6][v] - dF[4][v];
    J(2, v) = L * dF[6][v] - dF[5][v];
  }
  J(0, 0) += F[2];
  J(1, 1) += F[6];
  J(2, 0) += F[6];
  Eigen::Vector3d x(L, Lp, G);
  if (!algebra::guarded_newton_step(E, J, 1e-3, &x)) return;
  *l1 = x(0), *l2 = x(1), *g2 = x(2);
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
    M1t.col(i) *= 1.0 / M1t.col(i).norm();  // row equilibration (also catches x' = 0)
  }
  if (!M1t.allFinite()) return 0;
  Eigen::Matrix<double, 8, 3> N;  // columns n1, n2, n3
  if (!linalg::orthonormal_null_space(M1t, &N, kPivotTol)) return 0;
  const Vec8 n1 = N.col(0), n2 = N.col(1), n3 = N.col(2);

  // 2–4. The 7×13 matrix M2 on v2 = [h31 h32 h33 λh33 λ'γ1 | λγ1 γ1 | λ'γ2 λγ2 λ' λ γ2 1] and
  // its G-J elimination on the first 7 columns, [I | f]. M2 is block triangular: the rows of
  // (8), (9) have no entries in the first five columns nor in λ'γ1, λ'γ2, λ' (hence
  // m6,8 = m6,10 = m7,8 = m7,10 = 0), and the point rows none in λγ1, λγ2, λ. So the 2×2 block
  // of (8), (9) on (λγ1, γ1) gives f6, f7, and the 5×5 block of the point rows then f1…f5.
  // (8): v7 − λv3 = 0 and (9): v8 − λv6 = 0 (0-based entries 6, 2 and 7, 5 of v1), on
  // [λγ1 γ1 | λ'γ2 λγ2 λ' λ γ2 1].
  Eigen::Matrix<double, 2, 8, Eigen::RowMajor> K;
  const int ia[2] = {6, 7}, ib[2] = {2, 5};
  for (int j = 0; j < 2; ++j) {
    const int a = ia[j], b = ib[j];
    K.row(j) << -n1(b), n1(a), 0.0, -n2(b), 0.0, -n3(b), n2(a), n3(a);
    K.row(j) *= 1.0 / K.row(j).norm();
  }
  if (!K.allFinite() || !algebra::gauss_jordan(&K, kPivotTol)) return 0;
  // The point rows on [h31 h32 h33 λh33 λ'γ1 | λ'γ2 λγ2 λ' λ γ2 1], with the γ1 column (s1)
  // moved to the right-hand side through γ1 = −f7·m.
  Eigen::Matrix<double, 5, 11, Eigen::RowMajor> P;
  for (int i = 0; i < 5; ++i) {
    const double x = x1[i].x(), y = x1[i].y(), xp = x2[i].x(), yp = x2[i].y();
    const double r2 = x * x + y * y, rp2 = xp * xp + yp * yp;
    Vec8 u;  // x'(Hx)1 + y'(Hx)2 = u · v1
    u << xp * x, xp * y, xp, yp * x, yp * y, yp, xp * r2, yp * r2;
    const double s1 = u.dot(n1), s2 = u.dot(n2), s3 = u.dot(n3);
    P.row(i) << -rp2 * x, -rp2 * y, -rp2, -rp2 * r2, rp2 * s1, rp2 * s2, 0.0, rp2 * s3, 0.0, s2, s3;
    P.row(i).tail<6>() -= s1 * K.row(1).tail<6>();
    P.row(i) *= 1.0 / P.row(i).norm();
  }
  if (!P.allFinite() || !algebra::gauss_jordan(&P, kPivotTol)) return 0;
  Mat76 f;  // rows f1 … f7 on [λ'γ2 λγ2 λ' λ γ2 1]
  f.topRows<5>() = P.rightCols<6>();
  f.bottomRows<2>() = K.rightCols<6>();
  if (!f.allFinite()) return 0;
  double e1[10], e2[8], e3[6];
  system20(f, e1, e2, e3);

  // 5. The template (h5l1l2_template.h). Forward elimination (partial pivoting) of its square
  // block leaves, in the last kR rows, the reducible monomials in terms of B alone
  // (algebra/elimination_template.h).
  Template T = Template::Zero();
  tpl::fill(T, e1, e2, e3);
  if (!T.allFinite()) return 0;
  Eigen::Matrix<double, tpl::kR, tpl::kB> XR;  // R_j + XR(j, :)·B = 0
  if (!algebra::reduce_fixed_basis<tpl::kE, tpl::kR, tpl::kB>(&T, kPivotTol, &XR)) return 0;

  // Action matrix of multiplication by λ on B = (1, λ, γ2, λ', λ²): the rows for 1 and λ are
  // trivial (λ·1 = λ, λ·λ = λ²); the others are the rows of −XR for λγ2, λλ', λ³.
  const auto A = algebra::fixed_basis_action_matrix<tpl::kB>(tpl::kAction, XR);
  const RowB a = A.row(tpl::kG);   // λ·γ2 = a·B
  const RowB b = A.row(tpl::kLp);  // λ·λ' = b·B
  const RowB c = A.row(tpl::kL2);  // λ·λ² = c·B
  double lambdas[5];
  const int n_roots = action_eigenvalues(a, b, c, lambdas);

  // 6–7. The eigenvector (B at the solution), the polish and back substitution, per root.
  for (int k = 0; k < n_roots; ++k) {
    double l1 = lambdas[k], g2, l2;
    if (!action_eigenvector(a, b, c, l1, &g2, &l2)) continue;
    polish20(f, &l1, &l2, &g2);
    Vec6 m;  // [λ'γ2 λγ2 λ' λ γ2 1]
    m << l2 * g2, l1 * g2, l2, l1, g2, 1.0;
    const double g1 = -f.row(6).dot(m);
    const Vec8 v1 = g1 * n1 + g2 * n2 + n3;
    Eigen::Matrix3d H;
    H << v1(0), v1(1), v1(2), v1(3), v1(4), v1(5), -f.row(0).dot(m), -f.row(1).dot(m), -f.row(2).dot(m);
    const double norm = H.norm();
    if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(l1) || !std::isfinite(l2)) continue;
    TwoViewModel model;
    model.M = H * (1.0 / norm);
    model.lambda1 = l1;
    model.lambda2 = l2;
    models->push_back(model);
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
