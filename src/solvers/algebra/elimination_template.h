// Applying a generated elimination template (Kukelova, Bujnak, Pajdla, "Automatic generator of
// minimal problem solvers", ECCV 2008; Byröd, Josephson, Åström, IJCV 2009).
//
// A template is a matrix T of monomial multiples of the equations, its columns ordered
// [E | R | B]: excess monomials E, reducible monomials R = x·B \ B (x the action variable) and
// the basis B. Eliminating the E and R columns leaves every R monomial as a combination of the
// basis monomials; the action matrix of x on B follows (action_matrix.h). Two ways of doing the
// elimination, by template size:
//   * reduce_fixed_basis: a small square [E R] block, fixed basis — in-place elimination with
//     partial pivoting, then the R rows by back substitution (h5l1l2, 13×18);
//   * BasisSelectingTemplate: B replaced by a larger set P of permissible monomials, the basis
//     chosen at run time among them by complete pivoting (f9l1l2, 113×137).
// (e6l's 39×95 template, whose action is 1/L, is eliminated in solvers/e6l.cpp: QR of its excess
// columns, then LU of its R block.)
// The scatter of the equations' coefficients into T is in the generated files.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "solvers/algebra/gaussian_elimination.h"

namespace radmatch::algebra {

// T: the (E + R) × (E + R + B) row-major template. Eliminates the square block with partial
// pivoting and solves the R rows into XR: R_j + XR(j, :)·B = 0. False if the block is
// numerically singular (a zero pivot, or one not above rel_tol times the largest) or the result
// is not finite. T is overwritten.
template <int E, int R, int B>
bool reduce_fixed_basis(Eigen::Matrix<double, E + R, E + R + B, Eigen::RowMajor>* Tp, double rel_tol,
                        Eigen::Matrix<double, R, B>* XR) {
  constexpr int kRows = E + R;
  auto& T = *Tp;
  PivotRange range;
  for (int k = 0; k < kRows; ++k) {
    int p = k;
    double best = std::abs(T(k, k));
    for (int i = k + 1; i < kRows; ++i) {
      const double v = std::abs(T(i, k));
      if (v > best) best = v, p = i;
    }
    if (!(best > 0.0)) return false;
    range.largest = std::max(range.largest, best);
    range.smallest = std::min(range.smallest, best);
    if (p != k) T.row(k).swap(T.row(p));
    const double inv = 1.0 / T(k, k);
    for (int i = k + 1; i < kRows; ++i) {
      const double f = T(i, k) * inv;
      // Whole rows (fixed size, vectorised; rows are moved, not permuted, for the same reason):
      // the columns < k of row k hold stale values that only ever land in columns never read
      // again.
      if (f != 0.0) T.row(i) -= f * T.row(k);
    }
  }
  if (!range.regular(rel_tol)) return false;
  // The last R rows are upper triangular in the R columns: back substitution.
  for (int r = R - 1; r >= 0; --r) {
    const int row = E + r;
    Eigen::Matrix<double, 1, B> x = T.template block<1, B>(row, kRows);
    for (int q = r + 1; q < R; ++q) x -= T(row, E + q) * XR->row(q);
    XR->row(r) = x / T(row, row);
  }
  return XR->allFinite();
}

// A template with columns [E | R | P] and the basis (B of the P monomials) chosen at run time.
// T is row-major Rows × (E + R + P). Gaussian elimination with partial pivoting removes the E and
// R columns; the Rows − E − R rows left on P are factored with complete pivoting, whose
// non-pivot columns are the basis. Then every P and R monomial is known in terms of the basis.
template <int Rows, int E, int R, int P, int B>
class BasisSelectingTemplate {
 public:
  static constexpr int kElim = E + R;       // columns removed by Gaussian elimination
  static constexpr int kRest = Rows - kElim;  // rows left on the P columns
  static constexpr int kCols = kElim + P;
  static_assert(kRest == P - B, "the template leaves |P| − |B| rows on P");

  // abs_tol: the smallest pivot of the E and R columns (rows scaled to max |entry| 1);
  // lu_rel_tol: that of the basis selection, relative to the largest entry. T is overwritten.
  bool reduce(double* T, double abs_tol, double lu_rel_tol) {
    std::array<int, Rows> perm;
    PivotRange range;
    if (!eliminate_columns<Rows, kCols, kElim>(T, &perm, abs_tol, &range)) return false;
    Eigen::Matrix<double, kRest, P, Eigen::RowMajor> S;
    for (int i = 0; i < kRest; ++i)
      for (int k = 0; k < P; ++k) S(i, k) = T[perm[kElim + i] * kCols + kElim + k];
    if (!complete_pivot_lu<kRest, P>(&S, &cols_, lu_rel_tol)) return false;
    const Eigen::Matrix<double, kRest, B> Xe =
        -S.template leftCols<kRest>().template triangularView<Eigen::Upper>().solve(S.template rightCols<B>());
    // ZP: every P monomial as a combination of the basis monomials.
    for (int i = 0; i < kRest; ++i) ZP_.row(cols_[i]) = Xe.row(i);
    for (int j = 0; j < B; ++j) ZP_.row(cols_[kRest + j]) = Eigen::Matrix<double, 1, B>::Unit(j);
    // ZR from the R rows of the eliminated template, U_RR z_R + U_RP z_P = 0.
    Eigen::Matrix<double, R, R> URR;
    Eigen::Matrix<double, R, kRest> URP_elim;
    for (int i = 0; i < R; ++i) {
      const double* row = T + perm[E + i] * kCols;
      for (int k = 0; k < R; ++k) URR(i, k) = row[E + k];
      for (int k = 0; k < kRest; ++k) URP_elim(i, k) = row[kElim + cols_[k]];
      for (int j = 0; j < B; ++j) ZR_(i, j) = -row[kElim + cols_[kRest + j]];
    }
    ZR_.noalias() -= URP_elim * Xe;
    URR.template triangularView<Eigen::Upper>().solveInPlace(ZR_);
    return true;
  }
  // The P column of basis monomial j.
  int basis_column(int j) const { return cols_[kRest + j]; }
  // Monomial m in terms of the basis: m < R is R[m], otherwise P[m − R].
  Eigen::Matrix<double, 1, B> monomial(int m) const {
    if (m < R) return ZR_.row(m);
    return ZP_.row(m - R);
  }
  const Eigen::Matrix<double, P, B>& p_monomials() const { return ZP_; }

 private:
  std::array<int, P> cols_;  // position → P column
  Eigen::Matrix<double, P, B> ZP_;
  Eigen::Matrix<double, R, B> ZR_;
};

}  // namespace radmatch::algebra
