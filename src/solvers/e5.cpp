// The five-point solver (Stewénius, Engels, Nistér 2006, §3), in radmatch's conventions (e5.h).
//
// 1. Each correspondence gives one row (r2 ⊗ r1)ᵀ e = 0 in e = vec_rows(E) (the rays scaled to
//    unit length first, so every row has unit norm). The 5×9 system has a 4-dimensional null
//    space; an orthonormal basis X, Y, Z, W comes from the Householder QR of its transpose
//    (no structural zeros, unlike an echelon basis), which also detects rank < 5.
// 2. E = xX + yY + zZ + W (dehomogenised at W's coefficient; the orthonormal basis makes a true
//    E with no W component a set of measure zero). The cubic constraints
//      det E = 0   and   2 EEᵀE − tr(EEᵀ) E = 0   (9 equations)
//    are 10 equations in the 20 monomials of degree ≤ 3 in (x, y, z), ordered
//      x³ x²y x²z xy² xyz xz² y³ y²z yz² z³ | x² xy xz y² yz z² x y z 1.
// 3. Gauss–Jordan elimination (partial pivoting) of the first 10 columns: [I | G], each cubic
//    monomial m_i = −G(i, :)·b on the basis b = (x², xy, xz, y², yz, z², x, y, z, 1). In
//    grevlex order these 10 rows are a Gröbner basis for generic data and b a basis of the
//    quotient ring (10 solutions).
// 4. The action matrix of multiplication by x: x·b_j is a cubic of the first six basis monomials
//    (x³, x²y, x²z, xy², xyz, xz², i.e. rows 0–5 of G) and a basis monomial for the last four
//    (x·x = x², x·y = xy, x·z = xz, x·1 = x). Its right eigenvectors are b at the solutions;
//    (x, y, z, 1) ~ entries 6..9 of the eigenvector give E = v6 X + v7 Y + v8 Z + v9 W without
//    dividing by v9 (solutions near the chart's infinity stay finite).
// 5. Only real eigenvalues are kept (Francis QR without vectors, solvers/algebra/eigenvalues.h;
//    each eigenvector is the null vector of A − μI), then each E gets one Gauss–Newton step on
//    the 10 cubic equations in the (x, y, z) chart of its largest coordinate, and is kept only if
//    its constraints (det E and the trace constraint, relative to ‖E‖³) are small. Measured on
//    10,000 random scenes (tests/test_solver_e5.cpp): the step takes the median log10 error of E
//    from −13.8 to −14.3 and the worst constraint residual from 5e-7 to 2e-15; ~13 µs per call
//    (BM_e5), of which the Francis QR is ~40 % and the null vectors ~30 %.
#include "solvers/e5.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "solvers/algebra/eigenvalues.h"
#include "solvers/algebra/gaussian_elimination.h"
#include "solvers/algebra/null_space.h"
#include "solvers/essential_constraints.h"
#include "solvers/sampled_lambda.h"

namespace radmatch {
namespace {

// Rank test of the 5×9 system (the column norms of its Householder QR, rows of unit norm).
constexpr double kRankTol = 1e-10;
// The 10×10 cubic block of step 3.
constexpr double kPivotTol = 1e-12;
// Eigenvalues with |Im| ≤ kImagTol (1 + |Re|) count as real (a real double root may come out as a
// close complex pair).
constexpr double kImagTol = 1e-8;
// A returned E satisfies its cubic constraints to this, relative to ‖E‖³ = 1.
constexpr double kConstraintTol = 1e-6;

// Polynomials in (x, y, z): linear (x, y, z, 1), quadratic (the basis b) and cubic (20 monomials).
using Lin = std::array<double, 4>;
using Quad = std::array<double, 10>;
using Cubic = std::array<double, 20>;

// Exponents of the 20 monomials in the order of step 2.
constexpr unsigned char kExp[20][3] = {{3, 0, 0}, {2, 1, 0}, {2, 0, 1}, {1, 2, 0}, {1, 1, 1}, {1, 0, 2}, {0, 3, 0},
                                       {0, 2, 1}, {0, 1, 2}, {0, 0, 3}, {2, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 2, 0},
                                       {0, 1, 1}, {0, 0, 2}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};
constexpr unsigned char kLinExp[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};

struct MonomialIndex {
  int idx[4][4][4] = {};
};
constexpr MonomialIndex make_index() {
  MonomialIndex m;
  for (int i = 0; i < 20; ++i) m.idx[kExp[i][0]][kExp[i][1]][kExp[i][2]] = i;
  return m;
}
constexpr MonomialIndex kIndex = make_index();

constexpr int index_of(int a, int b, int c) { return kIndex.idx[a][b][c]; }

// Products: linear × linear → quadratic (indices 10..19 of the cubic order, minus 10).
constexpr std::array<std::array<int, 4>, 4> make_ll() {
  std::array<std::array<int, 4>, 4> t{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      t[i][j] = index_of(kLinExp[i][0] + kLinExp[j][0], kLinExp[i][1] + kLinExp[j][1], kLinExp[i][2] + kLinExp[j][2]) -
                10;
  return t;
}
constexpr auto kLL = make_ll();

constexpr std::array<std::array<int, 4>, 10> make_ql() {
  std::array<std::array<int, 4>, 10> t{};
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 4; ++j)
      t[i][j] = index_of(kExp[10 + i][0] + kLinExp[j][0], kExp[10 + i][1] + kLinExp[j][1],
                         kExp[10 + i][2] + kLinExp[j][2]);
  return t;
}
constexpr auto kQL = make_ql();

Quad mul(const Lin& a, const Lin& b) {
  Quad q{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) q[kLL[i][j]] += a[i] * b[j];
  return q;
}

void add_mul(const Quad& a, const Lin& b, double s, Cubic* c) {
  for (int i = 0; i < 10; ++i) {
    const double ai = s * a[i];
    if (ai == 0.0) continue;
    for (int j = 0; j < 4; ++j) (*c)[kQL[i][j]] += ai * b[j];
  }
}

Quad sub(const Quad& a, const Quad& b) {
  Quad q;
  for (int i = 0; i < 10; ++i) q[i] = a[i] - b[i];
  return q;
}

using Basis = std::array<Eigen::Matrix3d, 4>;  // X, Y, Z, W

// The 10 cubic constraints of step 2 as rows of the 10×20 coefficient matrix.
Eigen::Matrix<double, 10, 20, Eigen::RowMajor> constraint_matrix(const Basis& N) {
  Lin L[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) L[i][j] = {N[0](i, j), N[1](i, j), N[2](i, j), N[3](i, j)};
  Eigen::Matrix<double, 10, 20, Eigen::RowMajor> M = Eigen::Matrix<double, 10, 20, Eigen::RowMajor>::Zero();
  // det E by the first row's cofactors.
  Cubic det{};
  add_mul(sub(mul(L[1][1], L[2][2]), mul(L[1][2], L[2][1])), L[0][0], 1.0, &det);
  add_mul(sub(mul(L[1][0], L[2][2]), mul(L[1][2], L[2][0])), L[0][1], -1.0, &det);
  add_mul(sub(mul(L[1][0], L[2][1]), mul(L[1][1], L[2][0])), L[0][2], 1.0, &det);
  for (int k = 0; k < 20; ++k) M(0, k) = det[k];
  // Λ = EEᵀ − ½ tr(EEᵀ) I (symmetric), then Λ E = 0.
  Quad S[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      Quad q{};
      for (int k = 0; k < 3; ++k) {
        const Quad p = mul(L[i][k], L[j][k]);
        for (int m = 0; m < 10; ++m) q[m] += p[m];
      }
      S[i][j] = S[j][i] = q;
    }
  Quad half_trace;
  for (int m = 0; m < 10; ++m) half_trace[m] = 0.5 * (S[0][0][m] + S[1][1][m] + S[2][2][m]);
  for (int i = 0; i < 3; ++i) S[i][i] = sub(S[i][i], half_trace);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Cubic c{};
      for (int k = 0; k < 3; ++k) add_mul(S[i][k], L[k][j], 1.0, &c);
      for (int k = 0; k < 20; ++k) M(1 + 3 * i + j, k) = c[k];
    }
  return M;
}

Eigen::Matrix3d combine(const Basis& N, const Eigen::Vector4d& v) {
  return v(0) * N[0] + v(1) * N[1] + v(2) * N[2] + v(3) * N[3];
}

// The derivative of essential_constraints along the direction D of E:
//   d det = ⟨cof E, D⟩,   dT = 2(D EᵀE + E Dᵀ E + EEᵀ D) − 2 tr(E Dᵀ) E − tr(EEᵀ) D.
Eigen::Matrix<double, 10, 1> directional_derivative(const Eigen::Matrix3d& E, const Eigen::Matrix3d& EtE,
                                                    const Eigen::Matrix3d& EEt, const Eigen::Matrix3d& cof,
                                                    const Eigen::Matrix3d& D) {
  Eigen::Matrix<double, 10, 1> d;
  d(0) = cof.cwiseProduct(D).sum();
  const Eigen::Matrix3d dT = 2.0 * (D * EtE + E * D.transpose() * E + EEt * D) -
                             2.0 * E.cwiseProduct(D).sum() * E - EEt.trace() * D;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d(1 + 3 * i + j) = dT(i, j);
  return d;
}

// One Gauss–Newton step on the constraints in the null-space coordinates v (E = Σ v_k N_k;
// ‖E‖ = ‖v‖ = 1 on entry as the N_k are orthonormal), with the largest |v_k| held fixed, kept if
// it lowers the residual; v leaves with unit norm. Returns the relative residual ‖r‖ / ‖E‖³.
double polish(const Basis& N, Eigen::Vector4d* v) {
  Eigen::Index fixed;
  v->cwiseAbs().maxCoeff(&fixed);
  const Eigen::Matrix3d E = combine(N, *v);
  const Eigen::Matrix<double, 10, 1> r = essential_constraints(E);
  const double before = r.norm();
  if (!std::isfinite(before)) return before;
  const Eigen::Matrix3d EtE = E.transpose() * E, EEt = E * E.transpose();
  Eigen::Matrix3d cof;
  cof.row(0) = E.row(1).cross(E.row(2));
  cof.row(1) = E.row(2).cross(E.row(0));
  cof.row(2) = E.row(0).cross(E.row(1));
  Eigen::Matrix<double, 10, 3> J;
  for (int k = 0, c = 0; k < 4; ++k)
    if (k != fixed) J.col(c++) = directional_derivative(E, EtE, EEt, cof, N[k]);
  const Eigen::Vector3d d = J.colPivHouseholderQr().solve(-r);
  if (!d.allFinite()) return before;
  Eigen::Vector4d w = *v;
  for (int k = 0, c = 0; k < 4; ++k)
    if (k != fixed) w(k) += d(c++);
  w /= w.norm();
  const double after = essential_constraints(combine(N, w)).norm();
  if (!(after <= before)) return before;
  *v = w;
  return after;
}

}  // namespace

int e5(std::span<const Eigen::Vector3d> rays1, std::span<const Eigen::Vector3d> rays2,
       std::vector<TwoViewModel>* models) {
  models->clear();
  if (rays1.size() < 5 || rays2.size() < 5) return 0;

  // 1. The epipolar rows, as the columns of a 9×5 matrix.
  Eigen::Matrix<double, 9, 5> At;
  for (int i = 0; i < 5; ++i) {
    const double n1 = rays1[i].norm(), n2 = rays2[i].norm();
    if (!(n1 > 0.0) || !(n2 > 0.0) || !std::isfinite(n1) || !std::isfinite(n2)) return 0;
    const Eigen::Vector3d r1 = rays1[i] / n1, r2 = rays2[i] / n2;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) At(3 * a + b, i) = r2(a) * r1(b);
  }
  Eigen::Matrix<double, 9, 4> Nv;
  if (!linalg::orthonormal_null_space<9, 5>(At, &Nv, kRankTol)) return 0;
  Basis N;
  for (int k = 0; k < 4; ++k) N[k] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(Nv.col(k).data());

  // 2–3. The constraints, eliminated to [I | G].
  Eigen::Matrix<double, 10, 20, Eigen::RowMajor> M = constraint_matrix(N);
  if (!algebra::gauss_jordan<10, 20>(&M, kPivotTol) || !M.allFinite()) return 0;
  const auto G = M.rightCols<10>();

  // 4. Multiplication by x on b = (x², xy, xz, y², yz, z², x, y, z, 1).
  Eigen::Matrix<double, 10, 10> A = Eigen::Matrix<double, 10, 10>::Zero();
  for (int j = 0; j < 6; ++j) A.row(j) = -G.row(j);
  A(6, 0) = 1.0;  // x·x = x²
  A(7, 1) = 1.0;  // x·y = xy
  A(8, 2) = 1.0;  // x·z = xz
  A(9, 6) = 1.0;  // x·1 = x

  // 5. The real eigenvalues (Francis QR without vectors), each eigenvector the null vector of
  //    A − μI (Gaussian elimination with complete pivoting); (x, y, z, 1) ~ its entries 6..9.
  double wr[10], wi[10];
  if (!linalg::eigenvalues<10>(A, wr, wi)) return 0;
  for (int i = 0; i < 10; ++i) {
    if (!(std::abs(wi[i]) <= kImagTol * (1.0 + std::abs(wr[i])))) continue;
    if (wi[i] < 0.0) continue;  // a nearly real complex pair counts once
    Eigen::Matrix<double, 10, 10> S = A;
    S.diagonal().array() -= wr[i];
    Eigen::Matrix<double, 10, 1> b;
    if (!linalg::null_vector_singular<10>(S, &b, 0.0)) continue;
    Eigen::Vector4d v = b.tail<4>();
    const double norm = v.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    v /= norm;
    const double residual = polish(N, &v);
    if (!(residual <= kConstraintTol)) continue;
    Eigen::Matrix3d E = combine(N, v);
    const double en = E.norm();
    if (!(en > 0.0) || !std::isfinite(en)) continue;
    E /= en;
    if (!E.allFinite()) continue;
    models->push_back({E, 0.0, 0.0});
  }
  return static_cast<int>(models->size());
}

int e5(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1, double focal2,
       std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 5 || x2.size() < 5) return 0;
  if (!(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) || !std::isfinite(focal2)) return 0;
  std::array<Eigen::Vector3d, 5> r1, r2;
  for (int i = 0; i < 5; ++i) {
    r1[i] = Eigen::Vector3d(x1[i].x() / focal1, x1[i].y() / focal1, 1.0);
    r2[i] = Eigen::Vector3d(x2[i].x() / focal2, x2[i].y() / focal2, 1.0);
  }
  return e5(std::span<const Eigen::Vector3d>(r1), std::span<const Eigen::Vector3d>(r2), models);
}

int e5(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models) {
  return e5(x1, x2, 1.0, 1.0, models);
}

int e5_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2, double focal1,
                      double focal2, std::vector<TwoViewModel>* models, std::span<const double> grid) {
  models->clear();
  if (x1.size() < 5 || x2.size() < 5) return 0;
  if (!(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) || !std::isfinite(focal2)) return 0;
  thread_local std::vector<TwoViewModel> solutions;  // no allocation per draw
  std::array<Eigen::Vector2d, 5> p1, p2;
  for (const double lambda : grid) {
    if (!undistort_sample(x1, lambda, p1) || !undistort_sample(x2, lambda, p2)) continue;
    e5(std::span<const Eigen::Vector2d>(p1), std::span<const Eigen::Vector2d>(p2), focal1, focal2, &solutions);
    for (TwoViewModel s : solutions) {
      s.lambda1 = s.lambda2 = lambda;
      models->push_back(s);
    }
  }
  return static_cast<int>(models->size());
}

}  // namespace radmatch
