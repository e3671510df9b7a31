// Eigenvalues (only) of a small fixed-size real matrix: Householder reduction to Hessenberg
// form, then the Francis double-shift QR iteration of EISPACK's hqr (Wilkinson & Reinsch,
// Handbook for Automatic Computation II). No eigenvectors, no heap; several times faster than
// Eigen::EigenSolver for the 9×9 companion matrices of the QEP solvers, whose RealSchur runs
// on dynamic blocks.
#pragma once

#include <Eigen/Core>
#include <cfloat>
#include <cmath>

namespace radmatch::linalg {

// hqr on an upper Hessenberg a (overwritten): writes the N eigenvalues wr[i] + i·wi[i] (complex
// pairs adjacent, in no particular order) and returns true, or false if the iteration did not
// converge (or the input is not finite).
template <int N>
bool hqr(double (&a)[N][N], double wr[N], double wi[N]);

// The eigenvalues of M, as hqr.
template <int N>
bool eigenvalues(const Eigen::Matrix<double, N, N>& M, double wr[N], double wi[N]) {
  double a[N][N];
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a[i][j] = M(i, j);

  // Householder reduction to upper Hessenberg form: a ← P a P, P = I − 2vvᵀ/vᵀv.
  for (int k = 0; k + 2 < N; ++k) {
    double scale = 0.0;
    for (int i = k + 1; i < N; ++i) scale += std::abs(a[i][k]);
    if (scale == 0.0) continue;
    double v[N], vv = 0.0;
    for (int i = k + 1; i < N; ++i) {
      v[i] = a[i][k] / scale;
      vv += v[i] * v[i];
    }
    const double alpha = -std::copysign(std::sqrt(vv), v[k + 1]);
    vv -= v[k + 1] * alpha;  // |v − α e1|²/2 with v[k+1] ← v[k+1] − α below
    v[k + 1] -= alpha;
    if (vv == 0.0) continue;
    for (int j = k; j < N; ++j) {  // from the left, rows k+1…
      double s = 0.0;
      for (int i = k + 1; i < N; ++i) s += v[i] * a[i][j];
      s /= vv;
      for (int i = k + 1; i < N; ++i) a[i][j] -= s * v[i];
    }
    for (int i = 0; i < N; ++i) {  // from the right, columns k+1…
      double s = 0.0;
      for (int j = k + 1; j < N; ++j) s += a[i][j] * v[j];
      s /= vv;
      for (int j = k + 1; j < N; ++j) a[i][j] -= s * v[j];
    }
    for (int i = k + 2; i < N; ++i) a[i][k] = 0.0;
  }

  return hqr<N>(a, wr, wi);
}

// The eigenvalues of a matrix already in upper Hessenberg form (entries below the subdiagonal
// are ignored), e.g. from Eigen::HessenbergDecomposition, whose blocked reduction is faster for
// large N; as hqr.
template <int N>
bool hessenberg_eigenvalues(const Eigen::Matrix<double, N, N>& H, double wr[N], double wi[N]) {
  double a[N][N];
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a[i][j] = j + 1 >= i ? H(i, j) : 0.0;
  return hqr<N>(a, wr, wi);
}

template <int N>
bool hqr(double (&a)[N][N], double wr[N], double wi[N]) {
  double anorm = 0.0;
  for (int i = 0; i < N; ++i)
    for (int j = std::max(i - 1, 0); j < N; ++j) anorm += std::abs(a[i][j]);
  if (!std::isfinite(anorm)) return false;

  // hqr: deflate from the bottom; t accumulates the exceptional shifts.
  int nn = N - 1;
  double t = 0.0;
  while (nn >= 0) {
    int its = 0, l;
    do {
      for (l = nn; l >= 1; --l) {  // look for a negligible subdiagonal element
        double s = std::abs(a[l - 1][l - 1]) + std::abs(a[l][l]);
        if (s == 0.0) s = anorm;
        if (std::abs(a[l][l - 1]) <= DBL_EPSILON * s) {
          a[l][l - 1] = 0.0;
          break;
        }
      }
      double x = a[nn][nn];
      if (l == nn) {  // one root
        wr[nn] = x + t;
        wi[nn--] = 0.0;
      } else {
        double y = a[nn - 1][nn - 1];
        double w = a[nn][nn - 1] * a[nn - 1][nn];
        if (l == nn - 1) {  // two roots
          const double p = 0.5 * (y - x);
          const double q = p * p + w;
          double z = std::sqrt(std::abs(q));
          x += t;
          if (q >= 0.0) {
            z = p + std::copysign(z, p);
            wr[nn - 1] = wr[nn] = x + z;
            if (z != 0.0) wr[nn] = x - w / z;
            wi[nn - 1] = wi[nn] = 0.0;
          } else {
            wr[nn - 1] = wr[nn] = x + p;
            wi[nn - 1] = -(wi[nn] = z);
          }
          nn -= 2;
        } else {  // a double-shift QR step on rows/columns l…nn
          if (its == 60) return false;
          if (its == 10 || its == 20 || its == 40) {  // exceptional shift
            t += x;
            for (int i = 0; i <= nn; ++i) a[i][i] -= x;
            const double s = std::abs(a[nn][nn - 1]) + std::abs(a[nn - 1][nn - 2]);
            y = x = 0.75 * s;
            w = -0.4375 * s * s;
          }
          ++its;
          int m;
          double p = 0.0, q = 0.0, r = 0.0, z;
          for (m = nn - 2; m >= l; --m) {  // two small consecutive subdiagonal elements
            z = a[m][m];
            r = x - z;
            const double s0 = y - z;
            p = (r * s0 - w) / a[m + 1][m] + a[m][m + 1];
            q = a[m + 1][m + 1] - z - r - s0;
            r = a[m + 2][m + 1];
            const double s = std::abs(p) + std::abs(q) + std::abs(r);
            p /= s;
            q /= s;
            r /= s;
            if (m == l) break;
            const double u = std::abs(a[m][m - 1]) * (std::abs(q) + std::abs(r));
            const double v = std::abs(p) * (std::abs(a[m - 1][m - 1]) + std::abs(z) + std::abs(a[m + 1][m + 1]));
            if (u <= DBL_EPSILON * v) break;
          }
          for (int i = m + 2; i <= nn; ++i) {
            a[i][i - 2] = 0.0;
            if (i != m + 2) a[i][i - 3] = 0.0;
          }
          for (int k = m; k <= nn - 1; ++k) {
            if (k != m) {
              p = a[k][k - 1];
              q = a[k + 1][k - 1];
              r = k != nn - 1 ? a[k + 2][k - 1] : 0.0;
              x = std::abs(p) + std::abs(q) + std::abs(r);
              if (x != 0.0) {
                p /= x;
                q /= x;
                r /= x;
              }
            }
            const double s = std::copysign(std::sqrt(p * p + q * q + r * r), p);
            if (s == 0.0) continue;
            if (k == m) {
              if (l != m) a[k][k - 1] = -a[k][k - 1];
            } else {
              a[k][k - 1] = -s * x;
            }
            p += s;
            x = p / s;
            y = q / s;
            z = r / s;
            q /= p;
            r /= p;
            for (int j = k; j <= nn; ++j) {  // row modification
              p = a[k][j] + q * a[k + 1][j];
              if (k != nn - 1) {
                p += r * a[k + 2][j];
                a[k + 2][j] -= p * z;
              }
              a[k + 1][j] -= p * y;
              a[k][j] -= p * x;
            }
            const int mmin = nn < k + 3 ? nn : k + 3;
            for (int i = l; i <= mmin; ++i) {  // column modification
              p = x * a[i][k] + y * a[i][k + 1];
              if (k != nn - 1) {
                p += z * a[i][k + 2];
                a[i][k + 2] -= p * r;
              }
              a[i][k + 1] -= p * q;
              a[i][k] -= p;
            }
          }
        }
      }
    } while (l < nn - 1);
  }
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(wr[i]) || !std::isfinite(wi[i])) return false;
  return true;
}

}  // namespace radmatch::linalg
