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

// Forward elimination with partial pivoting of the square block T(:, 0:kRows); the last kR rows
// then hold R_j + (…)·B with an upper triangular R block, solved here into XR. False if the
// block is (numerically) singular.
bool reduce_template(Template* Tp, Eigen::Matrix<double, tpl::kR, tpl::kB>* XR) {
  Template& T = *Tp;
  double pmax = 0.0, pmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < tpl::kRows; ++k) {
    int p = k;
    double best = std::abs(T(k, k));
    for (int i = k + 1; i < tpl::kRows; ++i) {
      const double v = std::abs(T(i, k));
      if (v > best) best = v, p = i;
    }
    if (!(best > 0.0)) return false;
    pmax = std::max(pmax, best);
    pmin = std::min(pmin, best);
    if (p != k) T.row(k).swap(T.row(p));
    const double inv = 1.0 / T(k, k);
    for (int i = k + 1; i < tpl::kRows; ++i) {
      const double f = T(i, k) * inv;
      // Whole rows (fixed size, vectorised): the columns < k of row k hold stale values that
      // only ever land in columns that are never read again.
      if (f != 0.0) T.row(i) -= f * T.row(k);
    }
  }
  if (!(pmin > kPivotTol * pmax)) return false;
  for (int r = tpl::kR - 1; r >= 0; --r) {  // back substitution inside the R block only
    const int row = tpl::kE + r;
    RowB x = T.block<1, tpl::kB>(row, tpl::kRows);
    for (int q = r + 1; q < tpl::kR; ++q) x -= T(row, tpl::kE + q) * XR->row(q);
    XR->row(r) = x / T(row, row);
  }
  return XR->allFinite();
}

// An orthonormal basis of null(Aᵀ) for A 8×5: the last three columns of Q in the Householder
// QR of A (Q = H0 H1 … H4 applied to e5, e6, e7). False if A is rank deficient.
bool null_space(Eigen::Matrix<double, 8, 5> A, Eigen::Matrix<double, 8, 3>* N) {
  double beta[5], rmax = 0.0, rmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 5; ++k) {
    auto x = A.col(k);
    double sigma = 0.0;
    for (int i = k; i < 8; ++i) sigma += x(i) * x(i);
    const double norm = std::sqrt(sigma);
    if (!(norm > 0.0)) return false;
    const double alpha = x(k) >= 0.0 ? -norm : norm;  // R(k, k)
    rmax = std::max(rmax, norm);
    rmin = std::min(rmin, norm);
    // v = x(k:8) − α e_k stored in place; H_k = I − β v vᵀ.
    x(k) -= alpha;
    beta[k] = 1.0 / (norm * (norm + std::abs(x(k) + alpha)));  // 2 / |v|² = 1 / (|x|(|x| + |x_k|))
    for (int j = k + 1; j < 5; ++j) {
      double d = 0.0;
      for (int i = k; i < 8; ++i) d += x(i) * A(i, j);
      d *= beta[k];
      for (int i = k; i < 8; ++i) A(i, j) -= d * x(i);
    }
  }
  if (!(rmin > kPivotTol * rmax)) return false;
  N->setZero();
  (*N)(5, 0) = (*N)(6, 1) = (*N)(7, 2) = 1.0;
  for (int k = 4; k >= 0; --k) {
    for (int j = 0; j < 3; ++j) {
      double d = 0.0;
      for (int i = k; i < 8; ++i) d += A(i, k) * (*N)(i, j);
      d *= beta[k];
      for (int i = k; i < 8; ++i) (*N)(i, j) -= d * A(i, k);
    }
  }
  return N->allFinite();
}

// Gauss-Jordan elimination with partial pivoting of a row-major R×C matrix on its first R
// columns, to [I | X]. False if that block is (numerically) singular.
template <int R, int C>
bool gauss_jordan(Eigen::Matrix<double, R, C, Eigen::RowMajor>* Mp) {
  auto& M = *Mp;
  double pmax = 0.0, pmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < R; ++k) {
    int p = k;
    double best = std::abs(M(k, k));
    for (int i = k + 1; i < R; ++i) {
      const double v = std::abs(M(i, k));
      if (v > best) best = v, p = i;
    }
    if (!(best > 0.0)) return false;
    pmax = std::max(pmax, best);
    pmin = std::min(pmin, best);
    if (p != k) M.row(k).swap(M.row(p));
    M.row(k) *= 1.0 / M(k, k);
    for (int i = 0; i < R; ++i) {
      const double v = M(i, k);
      if (i != k && v != 0.0) M.row(i) -= v * M.row(k);  // whole rows: columns < k are done
    }
  }
  return pmin > kPivotTol * pmax;
}

// p(t) = Σ c[i] tⁱ, p'(t) and p''(t)/2, by Horner.
template <int N>
void horner(const double (&c)[N + 1], double t, double* p, double* dp, double* hdp2) {
  double v = c[N], d = 0.0, h = 0.0;
  for (int i = N - 1; i >= 0; --i) {
    h = h * t + d;
    d = d * t + v;
    v = v * t + c[i];
  }
  *p = v;
  *dp = d;
  *hdp2 = h;
}

template <int N>
double eval(const double (&c)[N + 1], double t) {
  double v = c[N];
  for (int i = N - 1; i >= 0; --i) v = v * t + c[i];
  return v;
}

// The root of p in the bracket [lo, hi] where p changes sign (p(lo) = plo, p(hi) = phi):
// Laguerre's method from the regula falsi point
// (cubically convergent, and fast from far away, unlike Newton on a quintic), safeguarded by
// bisection whenever a step leaves the bracket. It ends after a relative step ≤ tol: the error
// after it is then about tol³ (cubic convergence).
template <int N>
double bracketed_root(const double (&c)[N + 1], double lo, double hi, double plo, double phi, double tol) {
  double t = lo + (hi - lo) * (plo / (plo - phi));  // regula falsi start
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    double p, dp, hdp2;
    horner<N>(c, t, &p, &dp, &hdp2);
    if (p == 0.0) return t;
    if ((p < 0.0) == (plo < 0.0)) lo = t, plo = p; else hi = t;
    // t − N p / (p' ± √((N−1)((N−1)p'² − N p p''))), the sign that makes the step smallest.
    const double disc = (N - 1) * ((N - 1) * dp * dp - 2.0 * N * p * hdp2);
    const double den = disc >= 0.0 ? dp + std::copysign(std::sqrt(disc), dp) : N * dp;  // else Newton
    double next = t - N * p / den;
    // Converged (checked before the safeguard: at the root, rounding may point either way).
    if (std::abs(next - t) <= tol * std::abs(t) + 1e-300) return next;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // also catches 0/0 and NaN
    if (next == lo || next == hi) return next;
    t = next;
  }
  return t;
}

// The real roots of Σ c[i] tⁱ (c[N] ≠ 0) in (−bound, bound), ascending: the real roots of the
// derivative split the line into intervals where p is monotonic, each holding at most one.
// Top: the roots themselves (error about 1e-15, and the Newton polish on (20) follows); the
// derivatives' roots only bracket and need less (about 1e-9).
template <int N, bool Top = true>
int real_roots(const double (&c)[N + 1], double bound, double* roots) {
  if constexpr (N == 3 && !Top) {  // only ever the inflection points of the quintic: closed form
    // Viète / Cardano on t³ + a t² + b t + d, then one Newton step each.
    const double a = c[2] / c[3], b = c[1] / c[3], d = c[0] / c[3];
    const double Q = (a * a - 3.0 * b) / 9.0, R = (2.0 * a * a * a - 9.0 * a * b + 27.0 * d) / 54.0;
    const double Q3 = Q * Q * Q;
    double r[3];
    int m;
    if (R * R < Q3) {
      const double theta = std::acos(std::clamp(R / std::sqrt(Q3), -1.0, 1.0));
      const double s = -2.0 * std::sqrt(Q), tp = 2.0943951023931957;  // 2π/3
      r[0] = s * std::cos(theta / 3.0) - a / 3.0;
      r[1] = s * std::cos(theta / 3.0 + tp) - a / 3.0;
      r[2] = s * std::cos(theta / 3.0 - tp) - a / 3.0;
      m = 3;
    } else {
      const double A = -std::copysign(std::cbrt(std::abs(R) + std::sqrt(R * R - Q3)), R);
      r[0] = A + (A != 0.0 ? Q / A : 0.0) - a / 3.0;
      m = 1;
    }
    for (int i = 0; i < m; ++i) {
      double p, dp, hdp2;
      horner<3>(c, r[i], &p, &dp, &hdp2);
      if (dp != 0.0 && std::abs(p / dp) < 1e-3 * (1.0 + std::abs(r[i]))) r[i] -= p / dp;
    }
    if (m == 3) {  // sort three
      if (r[0] > r[1]) std::swap(r[0], r[1]);
      if (r[1] > r[2]) std::swap(r[1], r[2]);
      if (r[0] > r[1]) std::swap(r[0], r[1]);
    }
    int n = 0;
    for (int i = 0; i < m; ++i)
      if (std::abs(r[i]) < bound) roots[n++] = r[i];
    return n;
  } else if constexpr (N == 2) {
    const double disc = c[1] * c[1] - 4.0 * c[2] * c[0];
    if (!(disc >= 0.0)) return 0;
    const double q = -0.5 * (c[1] + std::copysign(std::sqrt(disc), c[1]));
    double r0 = q / c[2], r1 = q != 0.0 ? c[0] / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    int n = 0;
    if (std::abs(r0) < bound) roots[n++] = r0;
    if (std::abs(r1) < bound) roots[n++] = r1;
    return n;
  } else {
    double d[N];
    for (int i = 1; i <= N; ++i) d[i - 1] = i * c[i];
    double crit[N + 1];
    crit[0] = -bound;
    const int nc = real_roots<N - 1, false>(d, bound, crit + 1);
    crit[nc + 1] = bound;
    int n = 0;
    double plo = eval<N>(c, crit[0]);
    for (int i = 0; i <= nc; ++i) {
      const double phi = eval<N>(c, crit[i + 1]);
      if (plo == 0.0) {
        if (n == 0 || roots[n - 1] != crit[i]) roots[n++] = crit[i];
      } else if ((plo < 0.0) != (phi < 0.0) && phi != 0.0) {
        roots[n++] = bracketed_root<N>(c, crit[i], crit[i + 1], plo, phi, Top ? 1e-5 : 1e-3);
      }
      plo = phi;
    }
    if (plo == 0.0 && crit[nc + 1] != -bound) roots[n++] = crit[nc + 1];
    return n;
  }
}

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
  return real_roots<5>(p, bound, roots);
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
// E1 = λF3 − F4, E2 = λ'F7 − F5, E3 = λF7 − F6. The step is taken only if it is small (a
// nearly singular Jacobian could throw a spurious, ill-conditioned root anywhere).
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
  // Cramer's rule with the cofactors (J⁻¹ = adj(J)/det J).
  const Eigen::Vector3d c0 = J.row(1).cross(J.row(2)), c1 = J.row(2).cross(J.row(0)),
                        c2 = J.row(0).cross(J.row(1));
  const double det = J.row(0).dot(c0);
  const Eigen::Vector3d step = -(c0 * E(0) + c1 * E(1) + c2 * E(2)) / det;
  if (!step.allFinite() || !(step.norm() <= 1e-3 * (1.0 + std::sqrt(L * L + Lp * Lp + G * G)))) return;
  *l1 += step(0), *l2 += step(1), *g2 += step(2);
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
  if (!null_space(M1t, &N)) return 0;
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
  if (!K.allFinite() || !gauss_jordan(&K)) return 0;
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
  if (!P.allFinite() || !gauss_jordan(&P)) return 0;
  Mat76 f;  // rows f1 … f7 on [λ'γ2 λγ2 λ' λ γ2 1]
  f.topRows<5>() = P.rightCols<6>();
  f.bottomRows<2>() = K.rightCols<6>();
  if (!f.allFinite()) return 0;
  double e1[10], e2[8], e3[6];
  system20(f, e1, e2, e3);

  // 5. The template (h5l1l2_template.h). Forward elimination (partial pivoting) of its square
  // block leaves, in the last kR rows, the reducible monomials in terms of B alone.
  Template T = Template::Zero();
  tpl::fill(T, e1, e2, e3);
  if (!T.allFinite()) return 0;
  Eigen::Matrix<double, tpl::kR, tpl::kB> XR;  // R_j + XR(j, :)·B = 0
  if (!reduce_template(&T, &XR)) return 0;

  // Action matrix of multiplication by λ on B = (1, λ, γ2, λ', λ²): the rows for 1 and λ are
  // trivial (λ·1 = λ, λ·λ = λ²); the others are the rows of −XR for λγ2, λλ', λ³.
  const auto a = (-XR.row(~tpl::kAction[tpl::kG])).eval();   // λ·γ2 = a·B
  const auto b = (-XR.row(~tpl::kAction[tpl::kLp])).eval();  // λ·λ' = b·B
  const auto c = (-XR.row(~tpl::kAction[tpl::kL2])).eval();  // λ·λ² = c·B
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
