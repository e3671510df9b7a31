// Null spaces of small fixed-size matrices. null_space: R×C (R < C, full row rank expected) by
// Gauss–Jordan elimination with complete pivoting — cheaper than a Householder QR for the minimal
// solvers' 6×8 … 8×9 systems, and as stable in practice: every multiplier is at most 1 and the
// pivot order follows the data, so no particular unknown is assumed to be non-zero. Below it: the
// null vector of a singular square matrix, and an orthonormal null space by Householder QR.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace radmatch::linalg {

// On success writes C−R null-space vectors (columns of N, not orthonormal; each has a 1 in a
// distinct coordinate) and returns true. Returns false if a pivot falls below rank_tol times
// the first (largest) one, i.e. A has rank < R, or on non-finite input.
template <int R, int C>
bool null_space(const Eigen::Matrix<double, R, C>& A_in, Eigen::Matrix<double, C, C - R>* N, double rank_tol) {
  static_assert(R < C, "null_space needs a wide matrix");
  Eigen::Matrix<double, R, C, Eigen::RowMajor> A = A_in;  // row operations on contiguous rows
  int perm[C];
  for (int j = 0; j < C; ++j) perm[j] = j;
  double first_pivot = 0.0;
  for (int k = 0; k < R; ++k) {
    // Complete pivoting over the remaining block.
    int pi = k, pj = k;
    double best = -1.0;
    for (int j = k; j < C; ++j)
      for (int i = k; i < R; ++i)
        if (std::abs(A(i, j)) > best) {
          best = std::abs(A(i, j));
          pi = i;
          pj = j;
        }
    if (k == 0) first_pivot = best;
    if (!(best > rank_tol * first_pivot) || !(best > 0.0) || !std::isfinite(best)) return false;
    if (pi != k) A.row(pi).swap(A.row(k));
    if (pj != k) {
      A.col(pj).swap(A.col(k));
      std::swap(perm[pj], perm[k]);
    }
    const double inv = 1.0 / A(k, k);
    for (int j = k + 1; j < C; ++j) A(k, j) *= inv;
    A(k, k) = 1.0;
    for (int i = 0; i < R; ++i) {
      if (i == k) continue;
      const double m = A(i, k);
      if (m == 0.0) continue;
      for (int j = k + 1; j < C; ++j) A(i, j) -= m * A(k, j);
      A(i, k) = 0.0;
    }
  }
  // A = [I | B] in permuted columns: the null vectors are [−B; I], un-permuted.
  for (int f = 0; f < C - R; ++f) {
    for (int i = 0; i < R; ++i) (*N)(perm[i], f) = -A(i, R + f);
    for (int g = 0; g < C - R; ++g) (*N)(perm[R + g], f) = g == f ? 1.0 : 0.0;
  }
  return true;
}

}  // namespace radmatch::linalg

namespace radmatch::linalg {

// The null vector of a (numerically) singular N×N matrix: N−1 steps of Gaussian elimination
// with complete pivoting, then back substitution with the remaining unknown set to 1. The
// result is normalised to unit length. Returns false if the rank is below N−1 (a pivot below
// rank_tol times the first one) or on non-finite input.
template <int N>
bool null_vector_singular(const Eigen::Matrix<double, N, N>& A_in, Eigen::Matrix<double, N, 1>* v, double rank_tol) {
  Eigen::Matrix<double, N, N, Eigen::RowMajor> A = A_in;  // row operations on contiguous rows
  int perm[N];
  for (int j = 0; j < N; ++j) perm[j] = j;
  double first_pivot = 0.0;
  for (int k = 0; k < N - 1; ++k) {
    int pi = k, pj = k;
    double best = -1.0;
    for (int j = k; j < N; ++j)
      for (int i = k; i < N; ++i)
        if (std::abs(A(i, j)) > best) {
          best = std::abs(A(i, j));
          pi = i;
          pj = j;
        }
    if (k == 0) first_pivot = best;
    if (!(best > rank_tol * first_pivot) || !(best > 0.0) || !std::isfinite(best)) return false;
    if (pi != k) A.row(pi).swap(A.row(k));
    if (pj != k) {
      A.col(pj).swap(A.col(k));
      std::swap(perm[pj], perm[k]);
    }
    for (int i = k + 1; i < N; ++i) {
      const double m = A(i, k) / A(k, k);
      if (m == 0.0) continue;
      for (int j = k + 1; j < N; ++j) A(i, j) -= m * A(k, j);
      A(i, k) = 0.0;
    }
  }
  // Upper-triangular U (last row ≈ 0): solve U[0:N−1, 0:N−1] y = −U[0:N−1, N−1], y_{N−1} = 1.
  double y[N];
  y[N - 1] = 1.0;
  for (int i = N - 2; i >= 0; --i) {
    double s = -A(i, N - 1);
    for (int j = i + 1; j < N - 1; ++j) s -= A(i, j) * y[j];
    y[i] = s / A(i, i);
  }
  double norm2 = 0.0;
  for (int i = 0; i < N; ++i) norm2 += y[i] * y[i];
  const double inv = 1.0 / std::sqrt(norm2);
  if (!std::isfinite(inv)) return false;
  for (int i = 0; i < N; ++i) (*v)(perm[i]) = y[i] * inv;
  return true;
}

}  // namespace radmatch::linalg

namespace radmatch::linalg {

// An orthonormal basis of null(Aᵀ) for a tall C×R matrix A (R < C; its columns are the R
// constraint rows): the last C−R columns of Q in the Householder QR of A (Q = H0 H1 … H_{R−1}
// applied to e_R … e_{C−1}). Unlike the echelon basis of null_space() above it has no
// structural zeros. False if A is rank deficient (a column norm of the reduced matrix not above
// rel_tol times the largest), or on non-finite input.
template <int C, int R>
bool orthonormal_null_space(Eigen::Matrix<double, C, R> A, Eigen::Matrix<double, C, C - R>* N, double rel_tol) {
  static_assert(R < C, "orthonormal_null_space needs a tall matrix");
  double beta[R], rmax = 0.0, rmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < R; ++k) {
    auto x = A.col(k);
    double sigma = 0.0;
    for (int i = k; i < C; ++i) sigma += x(i) * x(i);
    const double norm = std::sqrt(sigma);
    if (!(norm > 0.0)) return false;
    const double alpha = x(k) >= 0.0 ? -norm : norm;  // R(k, k)
    rmax = std::max(rmax, norm);
    rmin = std::min(rmin, norm);
    // v = x(k:C) − α e_k stored in place; H_k = I − β v vᵀ.
    x(k) -= alpha;
    beta[k] = 1.0 / (norm * (norm + std::abs(x(k) + alpha)));  // 2 / |v|² = 1 / (|x|(|x| + |x_k|))
    for (int j = k + 1; j < R; ++j) {
      double d = 0.0;
      for (int i = k; i < C; ++i) d += x(i) * A(i, j);
      d *= beta[k];
      for (int i = k; i < C; ++i) A(i, j) -= d * x(i);
    }
  }
  if (!(rmin > rel_tol * rmax)) return false;
  N->setZero();
  for (int j = 0; j < C - R; ++j) (*N)(R + j, j) = 1.0;
  for (int k = R - 1; k >= 0; --k) {
    for (int j = 0; j < C - R; ++j) {
      double d = 0.0;
      for (int i = k; i < C; ++i) d += A(i, k) * (*N)(i, j);
      d *= beta[k];
      for (int i = k; i < C; ++i) (*N)(i, j) -= d * A(i, k);
    }
  }
  return N->allFinite();
}

}  // namespace radmatch::linalg
