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
// 4. Only the eigenvalues 1/L are taken (algebra/eigenvalues.h, no vectors), real or
//    nearly so (|Im| ≤ 0.3 (1 + |Re|): a root the template resolves poorly often comes out as a
//    complex pair), each giving a candidate λ. The chart e33 = 1 is poor for realistic motion:
//    with a small rotation E ≈ [t]× and |e33| ≪ ‖E‖ (0.01–0.1 on data-synth's general scenes)
//    and the template loses digits, differently in each frame. So steps 1–4 run in three frames
//    and the candidates are pooled: as given; with the images swapped (E ↦ Eᵀ: step 1 then
//    eliminates e31 in place of e13) and both rotated by π/2 about the distortion centre (ρ is
//    unchanged, E ↦ Rz E Rzᵀ); swapped and rotated by π/4. λ is the same in every frame.
// 5. E at each candidate λ without a chart: the linear six-point method (Philip 1996): the six
//    epipolar rows leave a 3-dimensional null space x N1 + y N2 + z N3, on which det E and
//    2EEᵀE − tr(EEᵀ)E are ten homogeneous cubics in (x, y, z) with the solution's monomial vector
//    as their common null vector.
// 6. Gauss-Newton on (E, λ) with ‖E‖ = 1 (17 equations in 10 unknowns, no chart either) polishes
//    it and rejects spurious candidates; the other frames' copies of a root are skipped.
// Measured on data-synth general scenes (tests/test_solver_e6l.cpp, 10,000 instances, λ in
// [−0.7, 0]): failures (no root within 1e-6) 0.76 %, median log10 λ error −14.1. With the same
// template, reading (a, b, c, L) from the eigenvectors and polishing P0..P10 in the chart (the
// earlier solver) lost 2.28 % with two frames at median −11.8: the eigenvalue was often right
// while the chart's readout was not. Two frames with steps 5–6: 1.2 % (3000 instances), one:
// 5.3 %. What is left is roots that no frame's template resolves to within 1e-2, or that sit in
// a cluster of real roots a few 1e-4 apart (the polish then finds a neighbour). Scaling E to
// diag(κ, κ, 1) E diag(κ, κ, 1) inside the constraints (which raises |e33| relative to the rest)
// changed nothing (2.05 → 1.95 % at κ = 0.3 with the earlier solver).
#include "solvers/e6l.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "solvers/algebra/action_matrix.h"
#include "solvers/algebra/dense_polynomial.h"
#include "solvers/algebra/eigenvalues.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/e6l_template.h"
#include "solvers/essential_constraints.h"

namespace radmatch {
namespace {

namespace tpl = e6l_template;

// Polynomials in (a, b, c, L) up to degree 6 (the degree of P2..P10).
using Poly = poly::DensePoly4<6>;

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

// The shift of step 3, in the units of λ (normalised units over the calibrated rays): physical
// division-model λ lie well inside (−2, 1).
constexpr double kLambda0 = 2.0;
// The template is solved for a' = a/σ, b' = b/σ, c' = c/σ (with e33 = 1 the other entries of a
// realistic E are several times larger than 1; σ balances the monomial columns).
constexpr double kSigma = 5.0;
// Candidates of step 4: eigenvalues with |Im| ≤ kImagTol (1 + |Re|); a root that the template
// resolves poorly often comes out as a complex pair.
constexpr double kImagTol = 0.3;
// Candidates beyond are no lens's: mostly eigenvalues near 0 (L → ∞), λ of 1e6 to 1e12, whose
// polish diverged (8 % of all candidates on data-synth scenes); the roots they cost are up to
// one per sample (mean 15.4 → 14.5), the failures none.
constexpr double kMaxAbsLambda = 1e3;
// The three frames of step 4.
struct Frame {
  double angle;  // both images rotated by this about the distortion centre
  bool swapped;  // image 1 and image 2 exchanged (E ↦ Eᵀ)
};
constexpr Frame kFrames[3] = {{0.0, false}, {1.5707963267948966, true}, {0.7853981633974483, true}};
using ActionMatrix = Eigen::Matrix<double, tpl::kB, tpl::kB>;
using TemplateMatrix = Eigen::Matrix<double, tpl::kRows, tpl::kCols>;

// Steps 1–4 in one frame: appends the candidate λ's (the template's eigenvalues 1/L).
void lambda_candidates(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
                       double focal2, const Frame& frame, std::vector<double>* lambdas) {
  if (frame.swapped) {
    std::swap(x1, x2);
    std::swap(focal1, focal2);
  }
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(frame.angle).toRotationMatrix();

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

  // Step 2: P0..P10 in the shifted L and the scaled a', b', c', each scaled to unit max-norm.
  const std::array<Poly, 11> P = system_polys(shift_lambda(g, kLambda0), kLambda0);
  double coef[tpl::kEquations][95];
  static_assert(sizeof(tpl::kMonomials[0]) / sizeof(tpl::kMonomials[0][0]) <= 95);
  for (int k = 0; k < tpl::kEquations; ++k) {
    double scale = 0.0;
    for (int j = 0; j < tpl::kSupport[k]; ++j) {
      const auto& e = tpl::kMonomials[k][j];
      coef[k][j] = P[k].c[mono(e[0], e[1], e[2], e[3])] * std::pow(kSigma, e[0] + e[1] + e[2]);
      scale = std::max(scale, std::abs(coef[k][j]));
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

  // Step 4: the eigenvalues 1/L (no vectors), real or nearly so.
  double wr[tpl::kB], wi[tpl::kB];
  if (!linalg::hessenberg_eigenvalues<tpl::kB>(Eigen::HessenbergDecomposition<ActionMatrix>(A).matrixH(), wr, wi))
    return;
  for (int i = 0; i < tpl::kB; ++i) {
    const double re = wr[i], im = wi[i];
    if (im < 0.0 || !(im <= kImagTol * (1.0 + std::abs(re))) || re == 0.0) continue;
    const double lambda = 1.0 / re + kLambda0;
    if (std::abs(lambda) <= kMaxAbsLambda) lambdas->push_back(lambda);
  }
}

// The calibrated ray (x_n/f, 1 + λ|x_n|²) of a distorted point.
Eigen::Vector3d ray(const Eigen::Vector2d& x, double focal, double lam) {
  return {x.x() / focal, x.y() / focal, 1.0 + lam * x.squaredNorm()};
}

// Homogeneous cubics in (x, y, z): monomial k is x^kCubic[k][0] y^… z^…, and the ten points
// (i, j, k)/3, i + j + k = 3, are unisolvent for them: a cubic's coefficients are
// cubic_interpolation_inverse() times its values there.
constexpr int kCubic[10][3] = {{3, 0, 0}, {2, 1, 0}, {2, 0, 1}, {1, 2, 0}, {1, 1, 1},
                               {1, 0, 2}, {0, 3, 0}, {0, 2, 1}, {0, 1, 2}, {0, 0, 3}};
const Eigen::Matrix<double, 10, 10>& cubic_interpolation_inverse() {
  static const Eigen::Matrix<double, 10, 10> inv = [] {
    Eigen::Matrix<double, 10, 10> V;
    for (int p = 0; p < 10; ++p)
      for (int m = 0; m < 10; ++m)
        V(p, m) = std::pow(kCubic[p][0] / 3.0, kCubic[m][0]) * std::pow(kCubic[p][1] / 3.0, kCubic[m][1]) *
                  std::pow(kCubic[p][2] / 3.0, kCubic[m][2]);
    return Eigen::Matrix<double, 10, 10>(V.inverse());
  }();
  return inv;
}

// Step 5, E at a known λ, chart-free: the linear six-point method (Philip 1996; Pizarro et al. 2003).
// The 6 epipolar rows leave a 3-dimensional null space E = x N1 + y N2 + z N3, on which the 10
// essential constraints are homogeneous cubics in (x, y, z): their 10 × 10 coefficient matrix
// has the monomial vector of the solution as its (least-squares) null vector.
bool essential_at_lambda(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
                         double focal2, double lam, Eigen::Matrix3d* E) {
  Eigen::Matrix<double, 6, 9> A;  // r2ᵀ E r1 in the entries of E (row-major)
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d a = ray(x1[i], focal1, lam), b = ray(x2[i], focal2, lam);
    for (int j = 0; j < 9; ++j) A(i, j) = b(j / 3) * a(j % 3);
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, 9, 6>> qr(A.transpose());
  const Eigen::Matrix<double, 9, 9> Q = qr.householderQ();
  Eigen::Matrix3d N[3];
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 9; ++j) N[k](j / 3, j % 3) = Q(j, 6 + k);
  Eigen::Matrix<double, 10, 10> values;  // column p: the constraints at point p
  for (int p = 0; p < 10; ++p)
    values.col(p) = essential_constraints((kCubic[p][0] * N[0] + kCubic[p][1] * N[1] + kCubic[p][2] * N[2]) / 3.0);
  const Eigen::Matrix<double, 10, 10> C = values.lazyProduct(cubic_interpolation_inverse().transpose());
  // The null vector: full-pivot LU P C Q = L U, then U's leading 9 × 9 block solved against its
  // last column (the smallest pivot's unknown set to 1).
  const Eigen::FullPivLU<Eigen::Matrix<double, 10, 10>> lu(C);
  const auto& U = lu.matrixLU();
  Eigen::Matrix<double, 10, 1> y;
  y(9) = 1.0;
  y.head<9>() = -U.topLeftCorner<9, 9>().triangularView<Eigen::Upper>().solve(U.block<9, 1>(0, 9));
  const Eigen::Matrix<double, 10, 1> m = lu.permutationQ() * y;
  if (!m.allFinite()) return false;
  // The ratios from the largest cube: x³ (0), y³ (6) or z³ (9).
  Eigen::Vector3d w;
  const double ax = std::abs(m(0)), ay = std::abs(m(6)), az = std::abs(m(9));
  if (ax >= ay && ax >= az)
    w << 1.0, m(1) / m(0), m(2) / m(0);
  else if (ay >= az)
    w << m(3) / m(6), 1.0, m(7) / m(6);
  else
    w << m(5) / m(9), m(8) / m(9), 1.0;
  *E = w(0) * N[0] + w(1) * N[1] + w(2) * N[2];
  const double n = E->norm();
  if (!std::isfinite(n) || !(n > 0.0)) return false;
  *E /= n;
  return true;
}

// Step 6, the polish: Gauss-Newton on x = (e11, e12, …, e33, λ) in the original frame, with no
// chart: the 6 epipolar constraints r2ᵀ E r1 (each row scaled to a unit coefficient vector), det E,
// the 9 entries of 2EEᵀE − tr(EEᵀ)E and ‖E‖² − 1: 17 equations, consistent at a root, whose
// Jacobian has full rank 10 there. Returns the largest |residual| (all are O(1) at ‖E‖ = 1).
struct Polish {
  using Vector = Eigen::Matrix<double, 10, 1>;
  using Residuals = Eigen::Matrix<double, 17, 1>;
  using Jacobian = Eigen::Matrix<double, 17, 10>;
};
double essential_lambda_residual(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                                 double focal1, double focal2, const Polish::Vector& x, Polish::Residuals* r,
                                 Polish::Jacobian* J) {
  Eigen::Matrix3d E;
  E << x(0), x(1), x(2), x(3), x(4), x(5), x(6), x(7), x(8);
  const double lam = x(9);
  for (int i = 0; i < 6; ++i) {
    const double rho1 = x1[i].squaredNorm(), rho2 = x2[i].squaredNorm();
    const Eigen::Vector3d a = ray(x1[i], focal1, lam), b = ray(x2[i], focal2, lam);
    const double w = 1.0 / (a.norm() * b.norm());  // ‖b aᵀ‖
    (*r)(i) = w * b.dot(E * a);
    if (J) {
      for (int j = 0; j < 9; ++j) (*J)(i, j) = w * b(j / 3) * a(j % 3);
      (*J)(i, 9) = w * (rho1 * b.dot(E.col(2)) + rho2 * E.row(2).dot(a));  // w's own change: 0 at a root
    }
  }
  r->segment<10>(6) = essential_constraints(E);
  (*r)(16) = E.squaredNorm() - 1.0;
  if (J) {
    J->block<11, 1>(6, 9).setZero();
    // d det E = tr(adj(E) dE): the cofactors; d(2EEᵀE − tr(EEᵀ)E) along each unit dE.
    Eigen::Matrix3d cof;
    cof << E.row(1).cross(E.row(2)), E.row(2).cross(E.row(0)), E.row(0).cross(E.row(1));
    const Eigen::Matrix3d EtE = E.transpose() * E, EEt = E * E.transpose();
    const double tr = EEt.trace();
    for (int j = 0; j < 9; ++j) {
      const int p = j / 3, q = j % 3;
      Eigen::Matrix3d dT = -2.0 * E(p, q) * E;  // −d tr(EEᵀ) E
      dT.row(p) += 2.0 * EtE.row(q);             // 2 dE EᵀE
      dT += 2.0 * E.col(q) * E.row(p);           // 2 E dEᵀ E
      dT.col(q) += 2.0 * EEt.col(p);             // 2 EEᵀ dE
      dT(p, q) -= tr;                            // −tr(EEᵀ) dE
      (*J)(6, j) = cof(p, q);
      for (int k = 0; k < 9; ++k) (*J)(7 + k, j) = dT(k / 3, k % 3);
      (*J)(16, j) = 2.0 * x(j);
    }
  }
  return r->cwiseAbs().maxCoeff();
}

// A candidate still above 1e-3 after 5 steps is taken as spurious (after 3 steps instead: 1.6 %
// failures against 1.2 %, 3000 instances with two frames).
algebra::NewtonOptions polish_options() {
  algebra::NewtonOptions o;
  o.max_steps = 12;
  o.residual_tol = 1e-15;
  o.step_tol = 1e-13;
  o.hopeless_after = 5;
  o.hopeless_residual = 1e-3;
  o.fail_on_bad_step = false;
  o.normal_equations = true;
  return o;
}
// A root: every residual of the polish below this.
constexpr double kRootResidual = 1e-10;
// Candidates closer than this (relative) to a root found are its copy from another frame.
constexpr double kSameRoot = 1e-7;

}  // namespace

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
        double focal2, std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 6 || x2.size() < 6 || !(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) ||
      !std::isfinite(focal2))
    return 0;
  std::vector<double> lambdas;
  lambdas.reserve(std::size(kFrames) * tpl::kB);
  for (const Frame& frame : kFrames) lambda_candidates(x1, x2, focal1, focal2, frame, &lambdas);
  const algebra::NewtonOptions polish = polish_options();
  auto system = [&](const Polish::Vector& y, Polish::Residuals* r, Polish::Jacobian* J) {
    return essential_lambda_residual(x1, x2, focal1, focal2, y, r, J);
  };
  for (const double lambda : lambdas) {
    bool known = false;  // another frame's copy of a root already found
    for (const auto& q : *models) known = known || std::abs(q.lambda1 - lambda) < kSameRoot * (1.0 + std::abs(lambda));
    if (known) continue;
    Eigen::Matrix3d E;
    if (!essential_at_lambda(x1, x2, focal1, focal2, lambda, &E)) continue;
    Polish::Vector x;
    for (int j = 0; j < 9; ++j) x(j) = E(j / 3, j % 3);
    x(9) = lambda;
    if (!(algebra::newton_polish<17, 10>(system, &x, polish) < kRootResidual)) continue;
    for (int j = 0; j < 9; ++j) E(j / 3, j % 3) = x(j);
    E /= E.norm();
    const double L = x(9);
    bool dup = false;
    for (const auto& q : *models)
      dup = dup || (std::abs(q.lambda1 - L) < 1e-8 * (1.0 + std::abs(L)) &&
                    std::min((q.M - E).norm(), (q.M + E).norm()) < 1e-6);
    if (!dup && std::isfinite(L) && E.allFinite()) models->push_back({E, L, L});
  }
  return static_cast<int>(models->size());
}

int e6l(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
        std::vector<TwoViewModel>* models) {
  return e6l(x1, x2, 1.0, 1.0, models);
}

}  // namespace radmatch
