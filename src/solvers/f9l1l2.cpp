// F9λ1λ2 (Kukelova & Pajdla, "Two minimal problems for cameras with radial distortion", §3.2)
// as a floating-point action-matrix solver.
//
// The maths, in radmatch's convention p2ᵀ F p1 = 0 (the transpose of the paper's eq. 13):
//  1. F33 = 1. Each correspondence is linear in the 16 monomials
//       [F11 F12 F21 F22 F31λ2 F31 F32λ2 F32 F13λ1 | F23λ1 λ1λ2 F13 F23 λ1 λ2 1];
//     eliminating the first nine (eq. 16) leaves a 9×7 matrix R and gives F11, F12, F21, F22,
//     F31, F32 as functions of a = F13, b = F23, λ1, λ2 (eq. 17).
//  2. Four equations in (a, b, λ1, λ2) (eq. 18): F31λ2 = λ2·F31, F32λ2 = λ2·F32, the ninth row
//     and det F = 0 (degrees 3, 3, 2, 5). Their 84 coefficients, polynomials in R, are in the
//     generated f9l1l2_template.inc.
//  3. Elimination template (generator: scripts/f9l1l2_template.py): monomial multiples of the
//     four equations, columns [E | R | P]. Gaussian elimination with partial pivoting removes
//     the E and R columns; the rows left on P are factored with complete pivoting, which chooses
//     at run time 24 well-conditioned basis monomials among the |P| permissible ones (the basis
//     selection of Byröd, Josephson & Åström, "Fast and stable polynomial equation solving and
//     its application to computer vision", IJCV 2009, who use column-pivoted QR). Every
//     monomial of P and of R = λ1·P \ P is then known in terms of the basis, which gives the
//     24×24 action matrix of λ1.
//  4. Its eigenvectors give the roots; the (near-)real ones are polished by Newton's method on
//     the four equations, back-substituted (eq. 17), filtered, made rank 2 and normalised.
//
// Conditioning. In ordinary two-view geometry the principal points nearly correspond, so F33
// is small next to F13, F23 and the unknowns a, b are large (typically 10–100); monomials up to
// degree 7 of such values ruin the template. a and b are therefore scaled by an estimate of
// |(F13, F23)| / |F33| taken from the pinhole linear 9-point F before the template is built.
// F33 ≈ 0 itself (the centre of image 1 on the epipolar line of the centre of image 2) is a
// degenerate configuration of this parametrisation.
#include "solvers/f9l1l2.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "geometry/matrix3.h"
#include "solvers/algebra/action_matrix.h"
#include "solvers/algebra/elimination_template.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/algebra/real_eigenpairs.h"
#include "solvers/f9l1l2_template.inc"

namespace radmatch {
namespace {

namespace t = f9l1l2_detail;

constexpr int kSolutions = 24;
using Template = algebra::BasisSelectingTemplate<t::kRows, t::kColsE, t::kColsR, t::kColsP, kSolutions>;
static_assert(Template::kCols == t::kCols);
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kMaxLambda = 10.0;

using Mat97 = Eigen::Matrix<double, 9, 7, Eigen::RowMajor>;
using Coeffs = std::array<double, t::kNumCoeffs>;

// Eq. 16: the 9×16 monomial matrix, Gauss–Jordan on its first nine columns. R = M1⁻¹ M2, so row
// i reads pivot_i + Σ_k R(i,k) m_k = 0 with m = [F23λ1, λ1λ2, F13, F23, λ1, λ2, 1].
bool eliminate_linear(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, Mat97* R) {
  Eigen::Matrix<double, 9, 9> M1;
  Eigen::Matrix<double, 9, 7> M2;
  for (int i = 0; i < 9; ++i) {
    const double u1 = x1[i].x(), v1 = x1[i].y(), u2 = x2[i].x(), v2 = x2[i].y();
    const double r1 = u1 * u1 + v1 * v1, r2 = u2 * u2 + v2 * v2;
    M1.row(i) << u2 * u1, u2 * v1, v2 * u1, v2 * v1, r2 * u1, u1, r2 * v1, v1, u2 * r1;
    M2.row(i) << v2 * r1, r1 * r2, u2, v2, r1, r2, 1.0;
  }
  Eigen::FullPivLU<Eigen::Matrix<double, 9, 9>> lu(M1);
  lu.setThreshold(1e-10);  // relative to the largest pivot
  if (!lu.isInvertible()) return false;  // repeated points and the like
  *R = lu.solve(M2);
  return R->allFinite();
}

// |(F13, F23)| / |F33| of the pinhole F fitted to the nine points (λ1 = λ2 = 0): the size of the
// unknowns a, b, used only to scale them. Radial distortion leaves the image centres fixed, so
// the estimate has the right order of magnitude even under strong distortion.
double estimate_ab_scale(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2) {
  Eigen::Matrix<double, 9, 9> A;
  for (int i = 0; i < 9; ++i) {
    const Eigen::Vector3d p1(x1[i].x(), x1[i].y(), 1.0), p2(x2[i].x(), x2[i].y(), 1.0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(i, 3 * r + c) = p2(r) * p1(c);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(A.transpose() * A);
  const auto f = es.eigenvectors().col(0);
  const double s = std::hypot(f(2), f(5)) / std::max(std::abs(f(8)), 1e-3 * f.norm());
  return std::isfinite(s) ? std::clamp(s, 1e-2, 1e3) : 1.0;
}

// Values of the four equations at x, their Jacobian (if J is not null) and Σ|c·monomial| per
// equation (the scale of the residual).
void evaluate(const Coeffs& c, const Eigen::Vector4d& x, Eigen::Vector4d* f, Eigen::Matrix4d* J,
              Eigen::Vector4d* size) {
  std::array<std::array<double, 6>, 4> pw;  // x_v^e, e ≤ 5
  for (int v = 0; v < 4; ++v) {
    pw[v][0] = 1.0;
    for (int e = 1; e < 6; ++e) pw[v][e] = pw[v][e - 1] * x(v);
  }
  f->setZero();
  size->setZero();
  if (J) J->setZero();
  for (int q = 0; q < 4; ++q) {
    for (int k = t::kEquationOffset[q]; k < t::kEquationOffset[q + 1]; ++k) {
      const unsigned char* e = t::kTermExponents[k];
      const double p0 = pw[0][e[0]], p1 = pw[1][e[1]], p2 = pw[2][e[2]], p3 = pw[3][e[3]];
      const double p01 = p0 * p1, p23 = p2 * p3;
      const double term = c[k] * p01 * p23;
      (*f)(q) += term;
      (*size)(q) += std::abs(term);
      if (!J) continue;
      // ∂/∂x_v: c·e_v·x_v^(e_v−1)·(product of the other three powers).
      if (e[0]) (*J)(q, 0) += c[k] * e[0] * pw[0][e[0] - 1] * p1 * p23;
      if (e[1]) (*J)(q, 1) += c[k] * e[1] * pw[1][e[1] - 1] * p0 * p23;
      if (e[2]) (*J)(q, 2) += c[k] * e[2] * pw[2][e[2] - 1] * p3 * p01;
      if (e[3]) (*J)(q, 3) += c[k] * e[3] * pw[3][e[3] - 1] * p2 * p01;
    }
  }
}

// Newton's method on the four equations (the action-matrix roots are accurate to about 1e-8, so
// two or three steps suffice); a root when every equation vanishes to 1e-9 of the sum of its
// terms' magnitudes.
constexpr double kRootResidual = 1e-9;
algebra::NewtonOptions polish_options() {
  algebra::NewtonOptions o;
  o.max_steps = 10;
  o.step_tol = 1e-10;
  o.max_abs = 1e8;
  return o;
}

// The residual of the four equations at x relative to their terms' magnitudes (the worst one).
double relative_residual(const Coeffs& c, const Eigen::Vector4d& x, Eigen::Vector4d* f, Eigen::Matrix4d* J) {
  Eigen::Vector4d size;
  evaluate(c, x, f, J, &size);
  double worst = 0.0;
  for (int q = 0; q < 4; ++q) {
    const double a = std::abs((*f)(q));
    const double rel = size(q) > 0.0 ? a / size(q) : a == 0.0 ? 0.0 : kInf;
    worst = std::isnan(rel) ? kInf : std::max(worst, rel);
  }
  return worst;
}

using Mat24 = Eigen::Matrix<double, kSolutions, kSolutions>;
using Vec24 = Eigen::Matrix<double, kSolutions, 1>;

bool same_solution(const TwoViewModel& a, const TwoViewModel& b) {
  return std::abs(a.lambda1 - b.lambda1) <= 1e-9 * (1.0 + std::abs(a.lambda1)) &&
         std::abs(a.lambda2 - b.lambda2) <= 1e-9 * (1.0 + std::abs(a.lambda2)) &&
         std::min((a.M - b.M).norm(), (a.M + b.M).norm()) <= 1e-7;
}

}  // namespace

int f9l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
           std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 9 || x2.size() < 9) return 0;
  for (int i = 0; i < 9; ++i)
    if (!x1[i].allFinite() || !x2[i].allFinite()) return 0;

  // 1. Eq. 16–17.
  Mat97 R;
  if (!eliminate_linear(x1, x2, &R)) return 0;

  // 2. Coefficients of eq. 18; scaled copy for the template (a = s·a', b = s·b'), each
  // equation normalised to max |coefficient| 1.
  Coeffs c, cs;
  t::equation_coefficients(R.data(), c.data());
  const double s = estimate_ab_scale(x1, x2);
  std::array<double, 6> s_pow;
  s_pow[0] = 1.0;
  for (int e = 1; e < 6; ++e) s_pow[e] = s_pow[e - 1] * s;
  for (int q = 0; q < 4; ++q) {
    double m = 0.0;
    for (int k = t::kEquationOffset[q]; k < t::kEquationOffset[q + 1]; ++k) {
      cs[k] = c[k] * s_pow[t::kTermExponents[k][0] + t::kTermExponents[k][1]];
      m = std::max(m, std::abs(cs[k]));
    }
    if (!(m > 0.0) || !std::isfinite(m)) return 0;
    for (int k = t::kEquationOffset[q]; k < t::kEquationOffset[q + 1]; ++k) cs[k] /= m;
  }

  // 3. The template (about 120 kB: thread-local rather than on the stack) and its elimination;
  // LU with complete pivoting of the rows left on P chooses the basis — the 24 columns it does
  // not pivot on (as good as column-pivoted QR here, at half the cost).
  thread_local std::array<double, t::kRows * t::kCols> T;
  T.fill(0.0);
  for (const auto& e : t::kScatter) T[e.row * t::kCols + e.col] = cs[e.coeff];
  Template tmpl;
  if (!tmpl.reduce(T.data(), 1e-14, 1e-13)) return 0;  // rows are scaled to max |entry| 1

  // Action matrix of λ1 on the basis: λ1·b_j is a P or an R monomial.
  const Mat24 AM = algebra::action_matrix<kSolutions>(
      [&](int j) { return tmpl.monomial(t::kActionTarget[tmpl.basis_column(j)]); });
  if (!AM.allFinite()) return 0;

  // 4. Roots. λ1 is an eigenvalue of AM and the eigenvector holds the basis monomials at the root.
  // Only the ~8 real roots of 24 matter (algebra/real_eigenpairs.h).
  algebra::RealEigenpairs<kSolutions> eig;
  if (!eig.compute(AM)) return 0;
  std::array<double, kSolutions> candidates;
  const int n_candidates = eig.near_real_eigenvalues(1.1 * kMaxLambda, 1e-2, &candidates);

  // Rows of ZP for 1, a', b', λ1, λ2, times the Hessenberg transformation: W·y are the values
  // of those monomials for an eigenvector y of H.
  Eigen::Matrix<double, 5, kSolutions> W;
  W.row(0) = tmpl.p_monomials().row(t::kPOne);
  for (int v = 0; v < 4; ++v) W.row(1 + v) = tmpl.p_monomials().row(t::kPVar[v]);
  eig.to_hessenberg_basis(&W);
  const std::array<double, 4> unscale = {s, s, 1.0, 1.0};
  const algebra::NewtonOptions polish = polish_options();
  for (int k = 0; k < n_candidates; ++k) {
    const Vec24 y = eig.hessenberg_eigenvector(candidates[k]);
    const Eigen::Matrix<double, 5, 1> vals = W * y;
    if (!(std::abs(vals(0)) > 1e-300)) continue;
    Eigen::Vector4d x;
    for (int i = 0; i < 4; ++i) x(i) = vals(1 + i) / vals(0) * unscale[i];
    const double residual = algebra::newton_polish<4, 4>(
        [&](const Eigen::Vector4d& z, Eigen::Vector4d* f, Eigen::Matrix4d* J) { return relative_residual(c, z, f, J); },
        &x, polish);
    if (!(residual <= kRootResidual)) continue;
    const double a = x(0), b = x(1), l1 = x(2), l2 = x(3);
    if (!(std::abs(l1) <= kMaxLambda) || !(std::abs(l2) <= kMaxLambda)) continue;

    // Eq. 17 back-substitution.
    Eigen::Matrix<double, 7, 1> m;
    m << b * l1, l1 * l2, a, b, l1, l2, 1.0;
    const Eigen::Matrix<double, 9, 1> g = R * m;
    Eigen::Matrix3d F;
    F << -g(0), -g(1), a, -g(2), -g(3), b, -g(5), -g(7), 1.0;
    // Rank 2 (det F = 0 holds to the accuracy of the root) and unit Frobenius norm.
    const auto unit = unit_rank_two(F);
    if (!unit) continue;
    TwoViewModel model{*unit, l1, l2};
    if (std::any_of(models->begin(), models->end(), [&](const TwoViewModel& o) { return same_solution(o, model); }))
      continue;
    models->push_back(model);
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
