// E6λ (Kukelova & Pajdla, §3.1) in radmatch's conventions (see e6l.h): rays
// r = (u, v, 1 + λρ), (u, v) = x_n/f, ρ = |x_n|², and r2ᵀ E r1 = 0 (the paper writes the
// transpose, p_uᵀ E p'_u = 0; the steps below are its steps with the roles of the images swapped).
//
// 1. With e33 = 1 (eq. 4 onwards) each correspondence gives one equation in the 15 monomials
//      X = (e11, e12, e21, e22, e13λ, e13, e23λ, e31λ, e32λ, λ², e23, e31, e32, λ, 1),
//    e.g. e13 appears as u2(1 + λρ1) and e33 = 1 as (1 + λρ2)(1 + λρ1). G-J elimination of the
//    first six columns (§3.1.1, eq. 7) gives rows "pivot_k + g_k = 0", g_k linear in the last 9
//    monomials, so (eq. 8) e11 = −g1, e12 = −g2, e21 = −g3, e22 = −g4, e13 = −g6.
// 2. The unknowns left are a = e23, b = e31, c = e32 and L = λ − λ0 (a fixed shift λ0, step 3),
//    and (eqs. 9–12)
//      P0 = g5 − λ g6 = 0                                 (degree 3, from λ·e13 = −g5),
//      P1 = det E = 0                                     (degree 5),
//      P2..P10 = 2 EEᵀE − tr(EEᵀ) E = 0                   (degree 5 and 6),
//    E = [[−g1, −g2, −g6], [−g3, −g4, a], [b, c, 1]], computed here by dense polynomial
//    arithmetic in (a, b, c, L) up to degree 6. 52 solutions.
// 3. The 39×95 elimination template of Martyushev, Vrablikova & Pajdla (CVPR 2022,
//    relpose_6p_rad), rebuilt and checked exactly over Z_p by scripts/e6l_template.py: 39
//    monomial multiples of P0..P10, columns [19 excess | 20 monomials R without L | 56 monomials
//    B with L]. QR of the excess columns, then the 20×20 R block gives R in terms of B, and
//    multiplication by 1/L maps B into B ∪ R: a 56×56 action matrix (52 roots, 4 spurious).
//    A root with L = 0 makes the R block singular; λ = 0 (no distortion) is common, so
//    L = λ − λ0 with λ0 outside the physical range (the supports do not change under the shift).
// 4. Real eigenvalues 1/L by Francis QR without Schur vectors, each eigenvector by one step of
//    inverse iteration (algebra/real_eigenpairs.h); (a, b, c, L) are read from the basis
//    monomials aL, bL, cL, L², L; Gauss-Newton on P0..P10 (up to 15 steps) polishes them and
//    rejects the spurious eigenvalues. E follows from step 1.
// 5. The chart e33 = 1 is poor for realistic motion: with a small rotation E ≈ [t]× and
//    |e33| ≪ ‖E‖ (0.01–0.1 on data-synth's general scenes), the solution is far out in the chart
//    and the template loses digits; a pure translation (e33 = 0) is out of reach. The loss depends
//    on the frame, so the problem is solved twice and the roots of the two are merged: as given,
//    and with the images swapped (E ↦ Eᵀ: step 1 then eliminates e31 in place of e13 and keeps
//    e13 among the unknowns) and both rotated by π/2 about the distortion centre (ρ is
//    unchanged, E ↦ Rz E Rzᵀ). Measured on data-synth general scenes (tests/test_solver_e6l.cpp,
//    10,000 instances): failures (no root within 1e-6) 3.32 % with the second solve only
//    rotated (by 0.7 rad), 2.28 % with it swapped and rotated by π/2 (2.18–2.49 % at other
//    angles); on 2000, 9.8 % with one solve, 2.0 % with three and 1.5 % with four (each solve
//    costs as much as the first). Median log10 λ error −11.8. A chart that does not vanish
//    (an off-diagonal entry of E) is the open work: it needs its own template, and its supports
//    reach degree 9 (g gains the cubic e33λ²). What does not help (measured on 1000 of these
//    scenes): the lost roots are eigenvalues 1e-2–1e-1 off, not polish failures (polishing the
//    real parts of complex pairs with |Im| up to 0.5 (1 + |Re|) as well recovers a fifth of
//    them at twice the time); scaling a, b, c by their true magnitude instead of kSigma loses
//    more (11.3 % against 9.8 % with one solve); and no change of frame that keeps the form
//    (x_n/f, 1 + λρ) of the rays — rotations about the centre, swapping the images, or adding
//    αu + βv to the third coordinate — changes e33 itself.
#include "solvers/e6l.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "solvers/algebra/action_matrix.h"
#include "solvers/algebra/dense_polynomial.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/algebra/real_eigenpairs.h"
#include "solvers/e6l_template.h"

namespace radmatch {
namespace {

namespace tpl = e6l_template;

// Polynomials in (a, b, c, L) up to degree 6 (the degree of P2..P10).
using Poly = poly::DensePoly4<6>;
constexpr const auto& kTable = poly::kMonomialTable4<6>;

int mono(int a, int b, int c, int d) { return Poly::monomial(a, b, c, d); }

// The last 9 monomials of X as (a, b, c, λ) exponents: aλ bλ cλ λ² a b c λ 1.
constexpr unsigned char kGMonos[9][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {0, 0, 0, 2}, {1, 0, 0, 0},
                                         {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}};

using Mat6x9 = Eigen::Matrix<double, 6, 9>;

// g written in L = λ − λ0 instead of λ: the same 9 monomials with λ → L (aλ = aL + λ0 a, …).
Mat6x9 shift_lambda(const Mat6x9& g, double l0) {
  Mat6x9 s = g;
  for (int v = 0; v < 3; ++v) s.col(4 + v) += l0 * g.col(v);                  // a, b, c
  s.col(7) += 2.0 * l0 * g.col(3);                                            // L
  s.col(8) += l0 * g.col(7) + l0 * l0 * g.col(3);                             // 1
  return s;
}

Poly g_poly(const Mat6x9& g, int k, double sign) {
  Poly p;
  p.deg = 2;
  for (int j = 0; j < 9; ++j) p.c[mono(kGMonos[j][0], kGMonos[j][1], kGMonos[j][2], kGMonos[j][3])] = sign * g(k, j);
  return p;
}

// P0..P10 of step 2 from the shifted g (λ = L + l0).
std::array<Poly, 11> system_polys(const Mat6x9& g, double l0) {
  std::array<std::array<Poly, 3>, 3> E;
  E[0] = {g_poly(g, 0, -1), g_poly(g, 1, -1), g_poly(g, 5, -1)};
  E[1] = {g_poly(g, 2, -1), g_poly(g, 3, -1), Poly::variable(0)};
  E[2] = {Poly::variable(1), Poly::variable(2), Poly{}};
  E[2][2].c[0] = 1.0;
  std::array<Poly, 11> P;
  // P0 = g5 − (L + l0) g6
  P[0] = g_poly(g, 4, 1);
  poly::mul_add(P[0], Poly::variable(3), g_poly(g, 5, 1), -1.0);
  poly::add(P[0], g_poly(g, 5, 1), -l0);
  // P1 = det E by cofactors of the first row.
  for (int j = 0; j < 3; ++j) {
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    Poly minor;
    poly::mul_add(minor, E[1][j1], E[2][j2], 1.0);
    poly::mul_add(minor, E[1][j2], E[2][j1], -1.0);
    poly::mul_add(P[1], E[0][j], minor, 1.0);
  }
  // P2..P10 = 2 EEᵀE − tr(EEᵀ) E, row-major.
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
// The readout of step 4: aL, bL, cL, L², L.
constexpr int kReadout[5] = {basis_index(1, 0, 0, 1), basis_index(0, 1, 0, 1), basis_index(0, 0, 1, 1),
                             basis_index(0, 0, 0, 2), basis_index(0, 0, 0, 1)};
static_assert(kReadout[0] >= 0 && kReadout[1] >= 0 && kReadout[2] >= 0 && kReadout[3] >= 0 && kReadout[4] >= 0,
              "the basis must contain aL, bL, cL, L², L");

// The shift of step 3, in the units of λ (normalised units over the calibrated rays): physical
// division-model λ lie well inside (−2, 1).
constexpr double kLambda0 = 2.0;
// The template is solved for a' = a/σ, b' = b/σ, c' = c/σ (with e33 = 1 the other entries of a
// realistic E are several times larger than 1; σ balances the monomial columns).
constexpr double kSigma = 5.0;
// Roots: relative residual of P0..P10 after the polish.
constexpr double kRootResidual = 1e-10;
// The solves of step 5: the frame as given, then the images swapped and rotated by π/2.
struct Frame {
  double angle;     // both images rotated by this about the distortion centre
  bool swapped;     // image 1 and image 2 exchanged (E ↦ Eᵀ)
};
constexpr Frame kFrames[2] = {{0.0, false}, {1.5707963267948966, true}};
using ActionMatrix = Eigen::Matrix<double, tpl::kB, tpl::kB>;
using TemplateMatrix = Eigen::Matrix<double, tpl::kRows, tpl::kCols>;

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

// Up to 15 steps, but a seed still 1e-3 off after 10 is a spurious eigenvalue, and a step below
// 1e-14 is converged: on 2000 noise-free scenes the same 3.45 % failures (with the earlier,
// rotated second solve), BM_e6l 1.65 → 1.43 ms (most candidates are spurious and ran all 15
// steps).
algebra::NewtonOptions polish_options() {
  algebra::NewtonOptions o;
  o.max_steps = 15;
  o.residual_tol = 1e-15;
  o.step_tol = 1e-14;
  o.hopeless_after = 10;
  o.hopeless_residual = 1e-3;
  o.fail_on_bad_step = false;
  return o;
}

// One solve in `frame` (step 5): appends the solutions not yet in *models, in the original frame.
void solve_in_frame(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
                    double focal2, const Frame& frame, std::vector<TwoViewModel>* models) {
  if (frame.swapped) {
    std::swap(x1, x2);
    std::swap(focal1, focal2);
  }
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(frame.angle).toRotationMatrix();
  Eigen::Matrix3d R3 = Eigen::Matrix3d::Identity();
  R3.topLeftCorner<2, 2>() = Rz;

  // Step 1: the 6×15 epipolar system on X, then G-J of its first six columns.
  Eigen::Matrix<double, 6, 15> M;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector2d p1 = Rz * x1[i] / focal1, p2 = Rz * x2[i] / focal2;
    const double u1 = p1.x(), v1 = p1.y();
    const double u2 = p2.x(), v2 = p2.y();
    const double r1 = x1[i].squaredNorm(), r2 = x2[i].squaredNorm();
    M.row(i) << u2 * u1, u2 * v1, v2 * u1, v2 * v1, u2 * r1, u2, v2 * r1, r2 * u1, r2 * v1, r1 * r2, v2, u1, v1,
        r1 + r2, 1.0;
  }
  if (!M.allFinite()) return;
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu6(M.leftCols<6>());
  if (lu6.rcond() < 1e-12) return;  // degenerate sample (e.g. repeated or collinear points)
  const Mat6x9 g = lu6.solve(M.rightCols<9>());

  // Step 2: P0..P10 in the shifted L, each scaled to unit max-norm; the template's copy also in
  // the scaled a', b', c'.
  const std::array<Poly, 11> P = system_polys(shift_lambda(g, kLambda0), kLambda0);
  double coef[tpl::kEquations][95];
  double pscale[tpl::kEquations];
  static_assert(sizeof(tpl::kMonomials[0]) / sizeof(tpl::kMonomials[0][0]) <= 95);
  for (int k = 0; k < tpl::kEquations; ++k) {
    double scale = 0.0;
    pscale[k] = 0.0;
    for (int j = 0; j < tpl::kSupport[k]; ++j) {
      const auto& e = tpl::kMonomials[k][j];
      const double c = P[k].c[mono(e[0], e[1], e[2], e[3])];
      coef[k][j] = c * std::pow(kSigma, e[0] + e[1] + e[2]);
      scale = std::max(scale, std::abs(coef[k][j]));
      pscale[k] = std::max(pscale[k], std::abs(c));
    }
    if (!(scale > 0.0) || !std::isfinite(scale)) return;
    for (int j = 0; j < tpl::kSupport[k]; ++j) coef[k][j] /= scale;
  }

  // Step 3: the template; QR of the excess columns, then the R block of the rows left.
  static_assert(tpl::kRows == tpl::kE + tpl::kR && tpl::kCols == tpl::kRows + tpl::kB);
  TemplateMatrix T = TemplateMatrix::Zero();
  for (const auto& en : tpl::kTemplate) T(en.row, en.col) = coef[en.eq][en.coeff];
  const Eigen::HouseholderQR<Eigen::Matrix<double, tpl::kRows, tpl::kE>> qr(T.leftCols<tpl::kE>());
  Eigen::Matrix<double, tpl::kRows, tpl::kR + tpl::kB> rest = T.rightCols<tpl::kR + tpl::kB>();
  rest.applyOnTheLeft(qr.householderQ().adjoint());
  const Eigen::PartialPivLU<Eigen::Matrix<double, tpl::kR, tpl::kR>> luR(rest.bottomLeftCorner<tpl::kR, tpl::kR>());
  if (!(luR.rcond() > 1e-16)) return;
  const Eigen::Matrix<double, tpl::kR, tpl::kB> XR = luR.solve(rest.bottomRightCorner<tpl::kR, tpl::kB>());
  if (!XR.allFinite()) return;
  const ActionMatrix A = algebra::fixed_basis_action_matrix<tpl::kB>(tpl::kAction, XR);

  // Step 4: real eigenvalues 1/L, eigenvectors → (a, b, c, L) → polish → E.
  algebra::RealEigenpairs<tpl::kB> eig;
  if (!eig.compute(A)) return;
  std::array<double, tpl::kB> candidates;
  const int n_candidates = eig.near_real_eigenvalues(std::numeric_limits<double>::infinity(), 1e-2, &candidates);
  Eigen::Matrix<double, 5, tpl::kB> W = Eigen::Matrix<double, 5, tpl::kB>::Zero();
  for (int i = 0; i < 5; ++i) W(i, kReadout[i]) = 1.0;
  eig.to_hessenberg_basis(&W);
  const algebra::NewtonOptions polish = polish_options();
  for (int k = 0; k < n_candidates; ++k) {
    const Eigen::Matrix<double, 5, 1> v = W * eig.hessenberg_eigenvector(candidates[k]);
    if (!(std::abs(v(4)) > 1e-300)) continue;
    Eigen::Vector4d x(kSigma * v(0) / v(4), kSigma * v(1) / v(4), kSigma * v(2) / v(4), v(3) / v(4));
    const double rel = algebra::newton_polish<11, 4>(
        [&](const Eigen::Vector4d& y, Eigen::Matrix<double, 11, 1>* r, Eigen::Matrix<double, 11, 4>* J) {
          return system_residual(P, pscale, y, r, J);
        },
        &x, polish);
    if (!(rel < kRootResidual)) continue;
    const double L = x[3] + kLambda0;
    bool dup = false;
    for (const auto& q : *models) dup = dup || std::abs(q.lambda1 - L) < 1e-9 * (1.0 + std::abs(L));
    if (dup) continue;
    const Eigen::Matrix<double, 9, 1> m =
        (Eigen::Matrix<double, 9, 1>() << x[0] * L, x[1] * L, x[2] * L, L * L, x[0], x[1], x[2], L, 1.0).finished();
    const Eigen::Matrix<double, 6, 1> gv = g * m;
    Eigen::Matrix3d E;
    E << -gv(0), -gv(1), -gv(5), -gv(2), -gv(3), x[0], x[1], x[2], 1.0;
    const double n = E.norm();
    if (!std::isfinite(n) || !std::isfinite(L) || !(n > 0.0)) continue;
    const Eigen::Matrix3d E0 = R3.transpose() * E * R3 / n;
    models->push_back({frame.swapped ? Eigen::Matrix3d(E0.transpose()) : E0, L, L});
  }
}

}  // namespace

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
        double focal2, std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 6 || x2.size() < 6 || !(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) ||
      !std::isfinite(focal2))
    return 0;
  for (const Frame& frame : kFrames) solve_in_frame(x1, x2, focal1, focal2, frame, models);
  return static_cast<int>(models->size());
}

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models) {
  return e6l(x1, x2, 1.0, 1.0, models);
}

}  // namespace radmatch
