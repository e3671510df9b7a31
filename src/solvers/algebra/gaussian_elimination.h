// Gaussian elimination kernels of the action-matrix solvers, on small fixed-size row-major
// matrices: partial pivoting on a leading block of columns (elimination templates), complete
// pivoting that also chooses columns (basis selection), and Gauss–Jordan to [I | X].
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace radmatch::algebra {

// The magnitudes of the pivots an elimination used.
struct PivotRange {
  double largest = 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  // Every pivot above rel_tol times the largest: the block is numerically regular.
  bool regular(double rel_tol) const { return smallest > rel_tol * largest; }
};

// Forward Gaussian elimination with partial pivoting of the columns [0, K) of the Rows × Cols
// row-major matrix T (raw storage). Rows are permuted through perm (position → stored row), not
// moved: afterwards the row at position j has its pivot in column j and zeros left of it, for
// j < K, and the rows at positions ≥ K have zeros in columns < K. Rows whose entry is an exact
// zero are skipped (templates are sparse). False as soon as the best pivot of a column is not
// above abs_tol (0: only exact zeros and NaN fail); *range gets the pivot magnitudes.
template <int Rows, int Cols, int K>
bool eliminate_columns(double* T, std::array<int, Rows>* perm, double abs_tol, PivotRange* range) {
  static_assert(K <= Rows && K <= Cols);
  for (int i = 0; i < Rows; ++i) (*perm)[i] = i;
  for (int j = 0; j < K; ++j) {
    int p = j;
    double best = std::abs(T[(*perm)[j] * Cols + j]);
    for (int i = j + 1; i < Rows; ++i) {
      const double v = std::abs(T[(*perm)[i] * Cols + j]);
      if (v > best) {
        best = v;
        p = i;
      }
    }
    if (!(best > abs_tol)) return false;
    range->largest = std::max(range->largest, best);
    range->smallest = std::min(range->smallest, best);
    std::swap((*perm)[j], (*perm)[p]);
    const double* pivot_row = T + (*perm)[j] * Cols;
    const double inv = 1.0 / pivot_row[j];
    for (int i = j + 1; i < Rows; ++i) {
      double* row = T + (*perm)[i] * Cols;
      if (row[j] == 0.0) continue;
      const double factor = row[j] * inv;
      row[j] = 0.0;
      for (int k = j + 1; k < Cols; ++k) row[k] -= factor * pivot_row[k];
    }
  }
  return true;
}

// LU with complete pivoting of the Rows × Cols block S (Rows < Cols), in place: S becomes
// [U1 U2] with U1 upper triangular, its columns permuted (cols[position] = original column). The
// Cols − Rows columns never chosen as pivots come last: for an elimination template, the basis
// (Byröd, Josephson & Åström, "Fast and stable polynomial equation solving and its application
// to computer vision", IJCV 2009, choose it by column-pivoted QR; complete-pivoting LU chooses
// as well here at half the cost). The column maxima for the next pivot search are gathered
// while the rows are updated. False if a pivot is not above rel_tol times the largest entry.
template <int Rows, int Cols>
bool complete_pivot_lu(Eigen::Matrix<double, Rows, Cols, Eigen::RowMajor>* S, std::array<int, Cols>* cols,
                       double rel_tol) {
  static_assert(Rows < Cols);
  double* A = S->data();
  constexpr int n = Cols;
  std::array<double, n> colmax;
  colmax.fill(0.0);
  for (int i = 0; i < Rows; ++i)
    for (int k = 0; k < n; ++k) colmax[k] = std::max(colmax[k], std::abs(A[i * n + k]));
  for (int k = 0; k < n; ++k) (*cols)[k] = k;
  const double scale = *std::max_element(colmax.begin(), colmax.end());
  for (int j = 0; j < Rows; ++j) {
    const int pc = static_cast<int>(std::max_element(colmax.begin() + j, colmax.end()) - colmax.begin());
    int pr = j;
    for (int i = j + 1; i < Rows; ++i)
      if (std::abs(A[i * n + pc]) > std::abs(A[pr * n + pc])) pr = i;
    if (!(std::abs(A[pr * n + pc]) > rel_tol * scale)) return false;
    if (pr != j)
      for (int k = 0; k < n; ++k) std::swap(A[pr * n + k], A[j * n + k]);
    if (pc != j) {
      for (int i = 0; i < Rows; ++i) std::swap(A[i * n + pc], A[i * n + j]);
      std::swap((*cols)[pc], (*cols)[j]);
      std::swap(colmax[pc], colmax[j]);
    }
    std::fill(colmax.begin() + j + 1, colmax.end(), 0.0);
    const double* pivot_row = A + j * n;
    const double inv = 1.0 / pivot_row[j];
    for (int i = j + 1; i < Rows; ++i) {
      double* row = A + i * n;
      const double factor = row[j] * inv;
      row[j] = 0.0;
      for (int k = j + 1; k < n; ++k) {
        row[k] -= factor * pivot_row[k];
        colmax[k] = std::max(colmax[k], std::abs(row[k]));
      }
    }
  }
  return true;
}

// Gauss–Jordan elimination with partial pivoting of a row-major R×C matrix on its first R
// columns, to [I | X]. False if that block is (numerically) singular: a zero pivot, or one not
// above rel_tol times the largest.
template <int R, int C>
bool gauss_jordan(Eigen::Matrix<double, R, C, Eigen::RowMajor>* Mp, double rel_tol) {
  auto& M = *Mp;
  PivotRange range;
  for (int k = 0; k < R; ++k) {
    int p = k;
    double best = std::abs(M(k, k));
    for (int i = k + 1; i < R; ++i) {
      const double v = std::abs(M(i, k));
      if (v > best) best = v, p = i;
    }
    if (!(best > 0.0)) return false;
    range.largest = std::max(range.largest, best);
    range.smallest = std::min(range.smallest, best);
    if (p != k) M.row(k).swap(M.row(p));
    M.row(k) *= 1.0 / M(k, k);
    for (int i = 0; i < R; ++i) {
      const double v = M(i, k);
      if (i != k && v != 0.0) M.row(i) -= v * M.row(k);  // whole rows: columns < k are done
    }
  }
  return range.regular(rel_tol);
}

}  // namespace radmatch::algebra
