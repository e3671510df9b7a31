// Row-by-row QR by Givens rotations for small fixed-size least-squares problems: no heap, and
// RᵀR = AᵀA without ever forming AᵀA (the condition number is not squared). Meant for
// entries of moderate size (squares must not overflow), as in the solvers here.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace radmatch::linalg {

// Folds the row a into R (N×C, upper triangular in its first N columns; columns N… carry
// right-hand sides along): afterwards R'ᵀR' = RᵀR + aᵀa. Start from R = 0.
template <int N, int C>
void givens_fold(Eigen::Matrix<double, N, C>& R, Eigen::Matrix<double, 1, C> a) {
  static_assert(N <= C, "R needs at least N columns");
  for (int j = 0; j < N; ++j) {
    if (a(j) == 0.0) continue;
    const double r = std::sqrt(R(j, j) * R(j, j) + a(j) * a(j));  // entries are O(1): no hypot needed
    const double c = R(j, j) / r, s = a(j) / r;
    R(j, j) = r;
    for (int k = j + 1; k < C; ++k) {
      const double t = c * R(j, k) + s * a(k);
      a(k) = c * a(k) - s * R(j, k);
      R(j, k) = t;
    }
  }
}

}  // namespace radmatch::linalg
