// F10λ1λ2 (Kukelova, Heller, Bujnak, Fitzgibbon & Pajdla, "Efficient solution to the epipolar
// geometry for radially distorted cameras", ICCV 2015): ten correspondences, F and λ1, λ2,
// through one univariate polynomial. Our own derivation, in radmatch's convention p2ᵀ F p1 = 0,
// p_i = (x_i, y_i, 1 + λ_i r_i), r_i = |x_i|²:
//
//  1. Each correspondence is linear in 16 monomials. Ten of them are eliminated (LU with
//     complete pivoting of the 10×10 block M1, pivots p = [F11 F12 F21 F22 F13 F23 λ1F13 λ1F23
//     λ2F31 λ2F32]); the other six, q = [F31 F32 F33 λ1F33 λ2F33 λ1λ2F33], stay free:
//     p = −G q with G = M1⁻¹ M2 (10×6). With s = (F31, F32, F33) and m = (1, λ1, λ2, λ1λ2),
//     q = (s1, s2, s3·m): the four F33-monomials are consistent by construction.
//  2. The other four consistency constraints, λ1F13 = λ1·F13, λ1F23 = λ1·F23 (rows 6, 7 of G
//     against rows 4, 5) and λ2F3j = λ2·F3j (rows 8, 9), are linear in s. With G[rows, cols]
//     0-based, half-open, and m as above:
//         K(λ1, λ2) s = 0,   K = [ G[6:8, 0:2] − λ1 G[4:6, 0:2]    (G[6:8, 2:6] − λ1 G[4:6, 2:6]) m ]
//                                [ G[8:10, 0:2] + λ2 I              G[8:10, 2:6] m                   ],
//     a 4×3 matrix whose entries have degrees ≤ (2, 1) in (λ1, λ2). A solution is a point
//     where K has rank 2 (codimension 2: finitely many; there are 10 for generic data).
//  3. The two 3×3 minors E_a = det K[{a, 2, 3}] (a = 0, 1) have degree 2 in λ1 and 3 in λ2.
//     Their resultant in λ2 (the determinant of the 3×3 Bézout matrix of two cubics) is a
//     polynomial R(λ1) of degree 12: the 10 solutions and two spurious roots, the λ1 where the
//     last two rows of K are dependent (det(G[8:10, 0:2] + λ2 I) = 0 and one more condition) and
//     both minors vanish without K losing rank. The spurious roots are not divided out
//     (deflation can be unstable); they fail the polish below like any other non-root.
//     Why λ2 is eliminated and not λ1: at a solution with F33 = 0, (G[8:10, 0:2] + λ2 I) r = 0
//     (r = (F31, F32)), so the true λ2 is also a root of det(G[8:10, 0:2] + λ2 I), the λ2 of
//     a spurious point. A resultant in λ1 would have a double root there, which a sign-change
//     root finder misses (it did, in 3 of 4 samples with F33 = 0). The spurious points' λ1 are
//     unrelated to the solutions', so R(λ1) keeps simple roots.
//  4. At each real root λ1 of R in (−11, 11): (1, λ2, λ2²) is the null vector of the Bézout
//     matrix, s the null vector of K; then Newton's method on K s = 0 (4 equations; λ1, λ2
//     and s with its largest entry fixed at 1) restores the digits the resultant lost and
//     rejects spurious roots. F follows from step 1 (no division: no entry of F is assumed
//     non-zero, and F33 = 0 is an ordinary case).
//  5. det F = 0 is not one of the equations (10 points over-determine F and λ1, λ2): exact
//     data give rank 2 to rounding, noisy data a full-rank F, which is replaced by its
//     nearest rank-2 matrix (SVD, smallest singular value zeroed), λ1, λ2 kept.
#include "solvers/f10l1l2.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "geometry/matrix3.h"
#include "solvers/algebra/newton_polish.h"
#include "solvers/algebra/real_roots.h"

namespace radmatch {
namespace {

constexpr double kMaxLambda = 10.0;
constexpr double kRootResidual = 1e-9;  // relative residual of K s = 0 that counts as a root
constexpr double kInf = std::numeric_limits<double>::infinity();

// Σ c[i][j] λ1^i λ2^j, degree ≤ I in λ1 and ≤ J in λ2.
template <int I, int J>
struct Bipoly {
  std::array<std::array<double, J + 1>, I + 1> c{};
};

template <int I1, int J1, int I2, int J2>
Bipoly<I1 + I2, J1 + J2> operator*(const Bipoly<I1, J1>& a, const Bipoly<I2, J2>& b) {
  Bipoly<I1 + I2, J1 + J2> out;
  for (int i = 0; i <= I1; ++i)
    for (int j = 0; j <= J1; ++j)
      for (int k = 0; k <= I2; ++k)
        for (int l = 0; l <= J2; ++l) out.c[i + k][j + l] += a.c[i][j] * b.c[k][l];
  return out;
}

// out += s · a (a of lower or equal degree).
template <int I, int J, int I2, int J2>
void add_to(Bipoly<I, J>* out, const Bipoly<I2, J2>& a, double s = 1.0) {
  static_assert(I2 <= I && J2 <= J);
  for (int i = 0; i <= I2; ++i)
    for (int j = 0; j <= J2; ++j) out->c[i][j] += s * a.c[i][j];
}

// Value, ∂/∂λ1, ∂/∂λ2 and Σ|terms| at (l1, l2).
template <int I, int J>
void evaluate(const Bipoly<I, J>& p, double l1, double l2, double* v, double* d1, double* d2, double* size) {
  double p1[I + 1], p2[J + 1];
  p1[0] = p2[0] = 1.0;
  for (int i = 1; i <= I; ++i) p1[i] = p1[i - 1] * l1;
  for (int j = 1; j <= J; ++j) p2[j] = p2[j - 1] * l2;
  *v = *d1 = *d2 = *size = 0.0;
  for (int i = 0; i <= I; ++i)
    for (int j = 0; j <= J; ++j) {
      const double c = p.c[i][j];
      if (c == 0.0) continue;
      const double t = c * p1[i] * p2[j];
      *v += t;
      *size += std::abs(t);
      if (i) *d1 += c * i * p1[i - 1] * p2[j];
      if (j) *d2 += c * j * p1[i] * p2[j - 1];
    }
}

// Σ a[i] tⁱ · Σ b[j] tʲ.
template <int N, int M>
std::array<double, N + M + 1> multiply(const std::array<double, N + 1>& a, const std::array<double, M + 1>& b) {
  std::array<double, N + M + 1> out{};
  for (int i = 0; i <= N; ++i)
    for (int j = 0; j <= M; ++j) out[i + j] += a[i] * b[j];
  return out;
}

template <size_t N>
std::array<double, N> add(std::array<double, N> a, const std::array<double, N>& b) {
  for (size_t i = 0; i < N; ++i) a[i] += b[i];
  return a;
}

template <size_t N>
std::array<double, N> subtract(std::array<double, N> a, const std::array<double, N>& b) {
  for (size_t i = 0; i < N; ++i) a[i] -= b[i];
  return a;
}

// K(λ1, λ2) of step 2, entry by entry (degrees: rows 0–1 (1, 0) | (2, 1); rows 2–3 (0, 1) | (1, 1)).
struct KMatrix {
  Bipoly<1, 0> top[2][2];
  Bipoly<2, 1> top_m[2];
  Bipoly<0, 1> bottom[2][2];
  Bipoly<1, 1> bottom_m[2];

  explicit KMatrix(const Eigen::Matrix<double, 10, 6>& G) {
    for (int a = 0; a < 2; ++a) {
      for (int j = 0; j < 2; ++j) {
        top[a][j].c[0][0] = G(6 + a, j);
        top[a][j].c[1][0] = -G(4 + a, j);
      }
      // (g − λ1 h)·(1, λ1, λ2, λ1λ2) with g, h the F33-monomial columns of rows 6+a, 4+a.
      const double g0 = G(6 + a, 2), g1 = G(6 + a, 3), g2 = G(6 + a, 4), g3 = G(6 + a, 5);
      const double h0 = G(4 + a, 2), h1 = G(4 + a, 3), h2 = G(4 + a, 4), h3 = G(4 + a, 5);
      auto& t = top_m[a].c;
      t[0][0] = g0;
      t[1][0] = g1 - h0;
      t[2][0] = -h1;
      t[0][1] = g2;
      t[1][1] = g3 - h2;
      t[2][1] = -h3;
      for (int j = 0; j < 2; ++j) {
        bottom[a][j].c[0][0] = G(8 + a, j);
        bottom[a][j].c[0][1] = a == j ? 1.0 : 0.0;
      }
      auto& b = bottom_m[a].c;
      b[0][0] = G(8 + a, 2);
      b[1][0] = G(8 + a, 3);
      b[0][1] = G(8 + a, 4);
      b[1][1] = G(8 + a, 5);
    }
  }

  // K, ∂K/∂λ1, ∂K/∂λ2 and the entries' Σ|terms| at (l1, l2).
  void evaluate_at(double l1, double l2, Eigen::Matrix<double, 4, 3>* K, Eigen::Matrix<double, 4, 3>* K1,
                   Eigen::Matrix<double, 4, 3>* K2, Eigen::Matrix<double, 4, 3>* S) const {
    for (int a = 0; a < 2; ++a) {
      for (int j = 0; j < 2; ++j) {
        evaluate(top[a][j], l1, l2, &(*K)(a, j), &(*K1)(a, j), &(*K2)(a, j), &(*S)(a, j));
        evaluate(bottom[a][j], l1, l2, &(*K)(2 + a, j), &(*K1)(2 + a, j), &(*K2)(2 + a, j), &(*S)(2 + a, j));
      }
      evaluate(top_m[a], l1, l2, &(*K)(a, 2), &(*K1)(a, 2), &(*K2)(a, 2), &(*S)(a, 2));
      evaluate(bottom_m[a], l1, l2, &(*K)(2 + a, 2), &(*K1)(2 + a, 2), &(*K2)(2 + a, 2), &(*S)(2 + a, 2));
    }
  }
};

// Step 1. Rows of the 10×16 system, pivot columns M1 and free columns M2; false for rank < 10
// (repeated, collinear or non-finite points) or a non-finite G.
bool eliminate_linear(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                      Eigen::Matrix<double, 10, 6>* G) {
  Eigen::Matrix<double, 10, 10> M1;
  Eigen::Matrix<double, 10, 6> M2;
  for (int i = 0; i < 10; ++i) {
    const double u1 = x1[i].x(), v1 = x1[i].y(), u2 = x2[i].x(), v2 = x2[i].y();
    const double r1 = u1 * u1 + v1 * v1, r2 = u2 * u2 + v2 * v2;
    M1.row(i) << u2 * u1, u2 * v1, v2 * u1, v2 * v1, u2, v2, u2 * r1, v2 * r1, r2 * u1, r2 * v1;
    M2.row(i) << u1, v1, 1.0, r1, r2, r1 * r2;
  }
  Eigen::FullPivLU<Eigen::Matrix<double, 10, 10>> lu(M1);
  lu.setThreshold(1e-10);  // relative to the largest pivot
  if (!lu.isInvertible()) return false;
  *G = lu.solve(M2);
  return G->allFinite();
}

// The null vector of a 4×3 matrix of rank 2: the largest cross product of two of its rows.
Eigen::Vector3d null_vector(const Eigen::Matrix<double, 4, 3>& K) {
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_norm = -1.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const Eigen::Vector3d c = K.row(i).transpose().cross(K.row(j).transpose());
      const double n = c.squaredNorm();
      if (n > best_norm) {
        best_norm = n;
        best = c;
      }
    }
  return best;
}

// Two roots of R polished onto one solution. Loose: near a double root (two real solutions about
// to merge) Newton converges slowly and leaves ~1e-8 differences; solutions closer than 1e-6 are
// one for every practical purpose.
bool same_solution(const TwoViewModel& a, const TwoViewModel& b) {
  return std::abs(a.lambda1 - b.lambda1) <= 1e-6 * (1.0 + std::abs(a.lambda1)) &&
         std::abs(a.lambda2 - b.lambda2) <= 1e-6 * (1.0 + std::abs(a.lambda2)) &&
         std::min((a.M - b.M).norm(), (a.M + b.M).norm()) <= 1e-5;
}

algebra::NewtonOptions polish_options() {
  algebra::NewtonOptions o;
  o.max_steps = 8;
  o.step_tol = 1e-11;
  o.max_abs = 1e6;
  return o;
}

}  // namespace

int f10l1l2(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
            std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 10 || x2.size() < 10) return 0;
  for (int i = 0; i < 10; ++i)
    if (!x1[i].allFinite() || !x2[i].allFinite()) return 0;

  // 1.
  Eigen::Matrix<double, 10, 6> G;
  if (!eliminate_linear(x1, x2, &G)) return 0;

  // 2–3. The minors E0, E1 by cofactors along their first row: the 2×2 minors of rows 2, 3.
  const KMatrix K(G);
  Bipoly<1, 2> C0, C1;
  add_to(&C0, K.bottom[0][1] * K.bottom_m[1]);
  add_to(&C0, K.bottom_m[0] * K.bottom[1][1], -1.0);
  add_to(&C1, K.bottom_m[0] * K.bottom[1][0]);
  add_to(&C1, K.bottom[0][0] * K.bottom_m[1], -1.0);
  Bipoly<0, 2> C2;
  add_to(&C2, K.bottom[0][0] * K.bottom[1][1]);
  add_to(&C2, K.bottom[0][1] * K.bottom[1][0], -1.0);
  // E0 = Σ a[k](λ1) λ2^k, E1 = Σ b[k](λ1) λ2^k: cubics in λ2 with quadratic coefficients.
  std::array<std::array<double, 3>, 4> a{}, b{};
  for (int r = 0; r < 2; ++r) {
    Bipoly<2, 3> E;
    add_to(&E, K.top[r][0] * C0);
    add_to(&E, K.top[r][1] * C1);
    add_to(&E, K.top_m[r] * C2);
    auto& dst = r == 0 ? a : b;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) dst[k][i] = E.c[i][k];
  }
  // Their resultant in λ2 as the determinant of the 3×3 Bézout matrix, m_kl = a_k b_l − a_l b_k:
  //   B = [m10 m20 m30; m20 m30+m21 m31; m30 m31 m32],  B (1, λ2, λ2²)ᵀ = 0 at a common root.
  const auto m = [&](int k, int l) { return subtract(multiply<2, 2>(a[k], b[l]), multiply<2, 2>(a[l], b[k])); };
  std::array<std::array<std::array<double, 5>, 3>, 3> B;
  B[0][0] = m(1, 0);
  B[0][1] = B[1][0] = m(2, 0);
  B[0][2] = B[2][0] = m(3, 0);
  B[1][1] = add(m(3, 0), m(2, 1));
  B[1][2] = B[2][1] = m(3, 1);
  B[2][2] = m(3, 2);
  const auto minor = [&](int i0, int j0, int i1, int j1) {
    return subtract(multiply<4, 4>(B[i0][j0], B[i1][j1]), multiply<4, 4>(B[i0][j1], B[i1][j0]));
  };
  const auto R = subtract(add(multiply<4, 8>(B[0][0], minor(1, 1, 2, 2)), multiply<4, 8>(B[0][2], minor(1, 0, 2, 1))),
                          multiply<4, 8>(B[0][1], minor(1, 0, 2, 2)));
  double Rn[13];
  double scale = 0.0;
  for (double c : R) scale = std::max(scale, std::abs(c));
  if (!(scale > 0.0) || !std::isfinite(scale)) return 0;
  for (int i = 0; i < 13; ++i) Rn[i] = R[i] / scale;
  if (Rn[12] == 0.0) Rn[12] = 1e-300;  // real_roots_in needs a non-zero leading coefficient
  double roots[12];
  const int n_roots = poly::real_roots_in<12>(Rn, 1.1 * kMaxLambda, roots);

  // 4.
  const algebra::NewtonOptions opt = polish_options();
  std::array<double, 12> residuals;  // of the models so far (at most one per root)
  for (int k = 0; k < n_roots; ++k) {
    const double l1 = roots[k];
    Eigen::Matrix3d Bv;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const auto& c = B[i][j];
        Bv(i, j) = (((c[4] * l1 + c[3]) * l1 + c[2]) * l1 + c[1]) * l1 + c[0];
      }
    // (1, λ2, λ2²) spans the null space of B: the largest cross product of two of its rows.
    Eigen::Vector3d nv = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d c = Bv.row(i).transpose().cross(Bv.row((i + 1) % 3).transpose());
      if (c.squaredNorm() > nv.squaredNorm()) nv = c;
    }
    const double l2 = std::abs(nv(0)) >= std::abs(nv(1)) ? nv(1) / nv(0) : nv(2) / nv(1);
    if (!std::isfinite(l2) || std::abs(l2) > 1.1 * kMaxLambda) continue;

    Eigen::Matrix<double, 4, 3> Km, K1, K2, S;
    K.evaluate_at(l1, l2, &Km, &K1, &K2, &S);
    Eigen::Vector3d s = null_vector(Km);
    Eigen::Index fixed;
    const double smax = s.cwiseAbs().maxCoeff(&fixed);
    if (!(smax > 0.0) || !s.allFinite()) continue;
    s /= s(fixed);
    const Eigen::Index f0 = fixed == 0 ? 1 : 0, f1 = fixed == 2 ? 1 : 2;

    // Newton on K(λ1, λ2) s = 0 in x = (λ1, λ2, s_f0, s_f1).
    Eigen::Vector4d x(l1, l2, s(f0), s(f1));
    const auto system = [&](const Eigen::Vector4d& z, Eigen::Vector4d* f, Eigen::Matrix4d* J) {
      Eigen::Vector3d sz;
      sz(fixed) = 1.0;
      sz(f0) = z(2);
      sz(f1) = z(3);
      K.evaluate_at(z(0), z(1), &Km, &K1, &K2, &S);
      *f = Km * sz;
      if (J) {
        J->col(0) = K1 * sz;
        J->col(1) = K2 * sz;
        J->col(2) = Km.col(f0);
        J->col(3) = Km.col(f1);
      }
      const Eigen::Vector4d size = S * sz.cwiseAbs();
      double worst = 0.0;
      for (int i = 0; i < 4; ++i) {
        const double rel = size(i) > 0.0 ? std::abs((*f)(i)) / size(i) : (*f)(i) == 0.0 ? 0.0 : kInf;
        worst = std::isnan(rel) ? kInf : std::max(worst, rel);
      }
      return worst;
    };
    const double residual = algebra::newton_polish<4, 4>(system, &x, opt);
    if (!(residual <= kRootResidual)) continue;
    const double L1 = x(0), L2 = x(1);
    if (!(std::abs(L1) <= kMaxLambda) || !(std::abs(L2) <= kMaxLambda)) continue;
    s(fixed) = 1.0;
    s(f0) = x(2);
    s(f1) = x(3);

    // Step 1 back-substitution: p = −G q.
    Eigen::Matrix<double, 6, 1> q;
    q << s(0), s(1), s(2), L1 * s(2), L2 * s(2), L1 * L2 * s(2);
    const Eigen::Matrix<double, 10, 1> p = -G * q;
    Eigen::Matrix3d F;
    F << p(0), p(1), p(4), p(2), p(3), p(5), s(0), s(1), s(2);
    // 5. Rank 2 and unit Frobenius norm.
    const auto unit = unit_rank_two(F);
    if (!unit) continue;
    TwoViewModel model{*unit, L1, L2};
    if (!model.M.allFinite()) continue;
    // A duplicate replaces the earlier copy if it polished to a smaller residual.
    const auto dup =
        std::find_if(models->begin(), models->end(), [&](const TwoViewModel& o) { return same_solution(o, model); });
    if (dup == models->end()) {
      residuals[models->size()] = residual;
      models->push_back(model);
    } else if (residual < residuals[dup - models->begin()]) {
      residuals[dup - models->begin()] = residual;
      *dup = model;
    }
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
