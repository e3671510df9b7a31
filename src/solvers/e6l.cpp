// E6λ (Kukelova & Pajdla, §3.1) in radmatch's conventions (see e6l.h): rays
// r = (u, v, 1 + λρ), (u, v) = x_n/f, ρ = |x_n|², and r2ᵀ E r1 = 0 (the paper writes the
// transpose, p_uᵀ E p'_u = 0; the steps below are its steps with the roles of the images swapped).
//
// 1. With e33 = 1 (eq. 4 onwards) each correspondence gives one equation in the 15 monomials
//      X = (e11, e12, e21, e22, e13λ, e13, e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1),
//    e.g. e13 appears as u2(1 + λρ1) and e33 = 1 as (1 + λρ2)(1 + λρ1). G-J elimination of the
//    first six columns (§3.1.1, eq. 7) gives rows "pivot_k + g_k = 0", g_k linear in the last 9
//    monomials, so (eq. 8) e11 = −g1, e12 = −g2, e21 = −g3, e22 = −g4, e13 = −g6.
// 2. The unknowns left are a = e23, b = e31, c = e32, L = λ, and (eqs. 9–12)
//      P0 = g5 − λ g6 = 0                                 (degree 3, from λ·e13 = −g5),
//      P1 = det E = 0                                     (degree 5),
//      P2..P10 = 2 EEᵀE − tr(EEᵀ) E = 0                   (degree 5 and 6),
//    E = [[−g1, −g2, −g6], [−g3, −g4, a], [b, c, 1]], computed here by dense polynomial
//    arithmetic in (a, b, c, L) up to degree 6. 52 solutions.
// 3. Action matrix for multiplication by λ on the 52 standard monomials of grevlex
//    a > b > c > λ (the paper's B of §3.1.2). The elimination template was derived for the actual
//    coefficient structure and verified exactly over Z_p by scripts/e6l_template.py: 204 monomial
//    multiples of P0..P10 on 256 monomials (180 excess, 24 reducible, 52 basis), i.e. one 204×204
//    LU with 52 right-hand sides (the paper's generator used G-J steps up to 147×182 on
//    successively generated polynomials).
// 4. The eigenvectors of the 52×52 action matrix are the basis monomials evaluated at the
//    solutions: a, b, c are read from them (divided by the entry of the monomial 1), λ is the
//    eigenvalue.
// 5. The template is NOT stable enough in double on its own (with e33 = 1 a realistic E has
//    |e33| ≪ the other entries: the solution is far out in the affine chart). Every eigenpair
//    therefore seeds Gauss-Newton on P0..P10, and only converged points are kept (duplicates
//    removed). E follows from step 1. Measured on data-synth general scenes (see
//    tests/test_solver_e6l.cpp): median log10 λ error ≈ −12, but ~20 % of samples — almost all
//    with |e33| < 0.03 ‖E‖ — lose the true solution. A dehomogenisation free of e33 (or a
//    larger template with basis selection) is the open work.
#include "solvers/e6l.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <complex>

#include "solvers/algebra/action_matrix.h"
#include "solvers/algebra/dense_polynomial.h"
#include "solvers/algebra/elimination_template.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/e6l_template.h"

namespace radmatch {
namespace {

namespace tpl = e6l_template;

// Polynomials in (a, b, c, L) up to degree 6 (the degree of P2..P10).
using Poly = poly::DensePoly4<6>;
constexpr int kMonos = Poly::kMonomials;
static_assert(kMonos == 210);
constexpr const auto& kTable = poly::kMonomialTable4<6>;

int mono(int a, int b, int c, int d) { return Poly::monomial(a, b, c, d); }

// The last 9 monomials of X as (a, b, c, L) exponents: aL bL cL L² a b c L 1.
constexpr unsigned char kGMonos[9][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {0, 0, 0, 2}, {1, 0, 0, 0},
                                         {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}};

using Mat6x9 = Eigen::Matrix<double, 6, 9>;

Poly g_poly(const Mat6x9& g, int k, double sign) {
  Poly p;
  p.deg = 2;
  for (int j = 0; j < 9; ++j) p.c[mono(kGMonos[j][0], kGMonos[j][1], kGMonos[j][2], kGMonos[j][3])] = sign * g(k, j);
  return p;
}

Poly variable(int v) { return Poly::variable(v); }

// P0..P10 of step 2.
std::array<Poly, 11> system_polys(const Mat6x9& g) {
  std::array<std::array<Poly, 3>, 3> E;
  E[0] = {g_poly(g, 0, -1), g_poly(g, 1, -1), g_poly(g, 5, -1)};
  E[1] = {g_poly(g, 2, -1), g_poly(g, 3, -1), variable(0)};
  E[2] = {variable(1), variable(2), Poly{}};
  E[2][2].c[0] = 1.0;
  std::array<Poly, 11> P;
  // P0 = g5 − L g6
  P[0] = g_poly(g, 4, 1);
  poly::mul_add(P[0], variable(3), g_poly(g, 5, 1), -1.0);
  // P1 = det E by cofactors of the first row.
  for (int j = 0; j < 3; ++j) {
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    Poly minor;
    poly::mul_add(minor, E[1][j1], E[2][j2], 1.0);
    poly::mul_add(minor, E[1][j2], E[2][j1], -1.0);
    poly::mul_add(P[1], E[0][j], minor, 1.0);
  }
  // P2..P10 = 2 EEᵀE − tr(EEᵀ) E
  std::array<std::array<Poly, 3>, 3> EEt;
  Poly tr;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) poly::mul_add(EEt[i][j], E[i][k], E[j][k], 1.0);
      if (i == j) poly::add(tr, EEt[i][i], 1.0);
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Poly& t = P[2 + 3 * i + j];
      for (int k = 0; k < 3; ++k) poly::mul_add(t, EEt[i][k], E[k][j], 2.0);
      poly::mul_add(t, tr, E[i][j], -1.0);
    }
  return P;
}

constexpr int basis_index(int a, int b, int c, int d) {
  for (int i = 0; i < tpl::kB; ++i)
    if (tpl::kBasis[i][0] == a && tpl::kBasis[i][1] == b && tpl::kBasis[i][2] == c && tpl::kBasis[i][3] == d)
      return i;
  return -1;
}
constexpr int kB1 = basis_index(0, 0, 0, 0), kBa = basis_index(1, 0, 0, 0), kBb = basis_index(0, 1, 0, 0),
              kBc = basis_index(0, 0, 1, 0);
static_assert(kB1 >= 0 && kBa >= 0 && kBb >= 0 && kBc >= 0, "the basis must contain 1, a, b, c");

// The template is solved for a' = a/σ, b' = b/σ, c' = c/σ: with e33 = 1 the other entries of a
// realistic E are several times larger than 1, and σ = 5 balances the monomial columns (measured:
// median log10 λ error −0.9 with σ = 1, −2.6 with σ = 5 before polishing).
constexpr double kSigma = 5.0;
// Every eigenvalue, real or not, seeds Gauss-Newton (an ill-conditioned template turns real
// roots into complex pairs); a seed is kept only if it converges.
constexpr int kPolishIterations = 15;
using ActionMatrix = Eigen::Matrix<double, tpl::kB, tpl::kB>;
using Template = algebra::DenseTemplate<tpl::kE, tpl::kR, tpl::kB>;
static_assert(Template::kRows == tpl::kRows && Template::kCols == tpl::kCols);

// P0..P10 at x = (a, b, c, L), each scaled to unit max-norm, for Gauss-Newton; returns the
// residual relative to the sum of the absolute values of the terms (0 = exact), the worst of the
// eleven.
double system_residual(const std::array<Poly, 11>& P, const double scale[11], const Eigen::Vector4d& x,
                       Eigen::Matrix<double, 11, 1>* r, Eigen::Matrix<double, 11, 4>* J) {
  poly::MonomialValues4<6> mv;
  poly::monomial_values(x.data(), mv);
  double worst = 0.0;
  for (int k = 0; k < 11; ++k) {
    double v = 0.0, mag = 0.0;
    double g[4] = {0, 0, 0, 0};
    for (int i = 0; i < kTable.upto[P[k].deg]; ++i) {
      const double c = P[k].c[i];
      if (c == 0.0) continue;
      v += c * mv.v[i];
      mag += std::abs(c * mv.v[i]);
      for (int q = 0; q < 4; ++q) g[q] += c * mv.d[q][i];
    }
    (*r)(k) = v / scale[k];
    if (J)
      for (int q = 0; q < 4; ++q) (*J)(k, q) = g[q] / scale[k];
    worst = std::max(worst, mag > 0.0 ? std::abs(v) / mag : 0.0);
  }
  return worst;
}

// Gauss-Newton from every seed (converged: relative residual < 1e-15; hopeless: > 1e-4 after 6
// steps); a non-finite step ends the iteration where it is.
algebra::NewtonOptions polish_options() {
  algebra::NewtonOptions o;
  o.max_steps = kPolishIterations;
  o.residual_tol = 1e-15;
  o.hopeless_after = 6;
  o.hopeless_residual = 1e-4;
  o.fail_on_bad_step = false;
  return o;
}

}  // namespace

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
        double focal2, std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 6 || x2.size() < 6 || !(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) ||
      !std::isfinite(focal2))
    return 0;

  // Step 1: the 6×15 epipolar system on X, then G-J of its first six columns.
  Eigen::Matrix<double, 6, 15> M;
  for (int i = 0; i < 6; ++i) {
    const double u1 = x1[i].x() / focal1, v1 = x1[i].y() / focal1;
    const double u2 = x2[i].x() / focal2, v2 = x2[i].y() / focal2;
    const double r1 = x1[i].squaredNorm(), r2 = x2[i].squaredNorm();
    M.row(i) << u2 * u1, u2 * v1, v2 * u1, v2 * v1, u2 * r1, u2, v2 * r1, r2 * u1, r2 * v1, r1 * r2, v2, u1, v1,
        r1 + r2, 1.0;
  }
  if (!M.allFinite()) return 0;
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu6(M.leftCols<6>());
  if (lu6.rcond() < 1e-12) return 0;  // degenerate sample (e.g. repeated or collinear points)
  const Mat6x9 g = lu6.solve(M.rightCols<9>());

  // Step 2: P0..P10, each scaled to unit max-norm (rows of the template are their multiples).
  const std::array<Poly, 11> P = system_polys(g);
  double coef[tpl::kEquations][95];
  double pscale[tpl::kEquations];
  static_assert(sizeof(tpl::kMonomials[0]) / sizeof(tpl::kMonomials[0][0]) <= 95);
  for (int k = 0; k < tpl::kEquations; ++k) {
    double scale = 0.0;
    for (int j = 0; j < tpl::kSupport[k]; ++j) {
      const auto& e = tpl::kMonomials[k][j];
      coef[k][j] = P[k].c[mono(e[0], e[1], e[2], e[3])] * std::pow(kSigma, e[0] + e[1] + e[2]);
      scale = std::max(scale, std::abs(coef[k][j]));
    }
    if (!(scale > 0.0) || !std::isfinite(scale)) return 0;
    pscale[k] = 0.0;
    for (int j = 0; j < tpl::kSupport[k]; ++j) {
      const auto& e = tpl::kMonomials[k][j];
      pscale[k] = std::max(pscale[k], std::abs(P[k].c[mono(e[0], e[1], e[2], e[3])]));
    }
    for (int j = 0; j < tpl::kSupport[k]; ++j) coef[k][j] /= scale;
  }

  // Step 3: the template, one LU of its square block, the action matrix.
  thread_local Template tmpl;
  Eigen::MatrixXd& T = tmpl.matrix();
  T.setZero();
  for (const auto& en : tpl::kTemplate) T(en.row, en.col) = coef[en.eq][en.coeff];
  if (!tmpl.reduce()) return 0;
  const ActionMatrix A = algebra::fixed_basis_action_matrix<tpl::kB>(tpl::kAction, tmpl.reducible());

  // Step 4: eigenvectors → (a, b, c, λ) → E.
  const Eigen::EigenSolver<ActionMatrix> es(A, true);
  if (es.info() != Eigen::Success) return 0;
  const auto& vals = es.eigenvalues();
  const auto vecs = es.eigenvectors();
  const algebra::NewtonOptions polish = polish_options();
  for (int s = 0; s < tpl::kB; ++s) {
    const std::complex<double> l = vals(s);
    const std::complex<double> v1 = vecs(kB1, s);
    if (std::abs(v1) < 1e-14 * vecs.col(s).norm()) continue;  // solution at infinity
    const double a = kSigma * (vecs(kBa, s) / v1).real(), b = kSigma * (vecs(kBb, s) / v1).real(), c = kSigma * (vecs(kBc, s) / v1).real();
    Eigen::Vector4d x(a, b, c, l.real());
    const double rel = algebra::newton_polish<11, 4>(
        [&](const Eigen::Vector4d& y, Eigen::Matrix<double, 11, 1>* r, Eigen::Matrix<double, 11, 4>* J) {
          return system_residual(P, pscale, y, r, J);
        },
        &x, polish);
    if (!(rel < 1e-10)) continue;
    const double L = x[3];
    bool dup = false;
    for (const auto& q : *models) dup = dup || std::abs(q.lambda1 - L) < 1e-9 * (1.0 + std::abs(L));
    if (dup) continue;
    const Eigen::Matrix<double, 9, 1> m = (Eigen::Matrix<double, 9, 1>() << x[0] * L, x[1] * L, x[2] * L, L * L, x[0], x[1], x[2], L, 1.0)
                                              .finished();
    const Eigen::Matrix<double, 6, 1> gv = g * m;
    Eigen::Matrix3d E;
    E << -gv(0), -gv(1), -gv(5), -gv(2), -gv(3), x[0], x[1], x[2], 1.0;
    const double n = E.norm();
    if (!std::isfinite(n) || !std::isfinite(L) || !(n > 0.0)) continue;
    models->push_back({E / n, L, L});
  }
  return static_cast<int>(models->size());
}

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models) {
  return e6l(x1, x2, 1.0, 1.0, models);
}

}  // namespace radmatch
