// Real roots of a univariate polynomial of fixed small degree inside a bound: the real roots of
// the derivatives split the line into intervals where p is monotonic, each holding at most one
// root, which Laguerre's method (safeguarded by bisection) finds. Used on the characteristic
// polynomials of small action matrices (h5l1l2's quintic).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

namespace radmatch::poly {

// p(t) = Σ c[i] tⁱ, p'(t) and p''(t)/2, by Horner.
template <int N>
void horner(const double (&c)[N + 1], double t, double* p, double* dp, double* hdp2) {
  double v = c[N], d = 0.0, h = 0.0;
  for (int i = N - 1; i >= 0; --i) {
    h = h * t + d;
    d = d * t + v;
    v = v * t + c[i];
  }
  *p = v;
  *dp = d;
  *hdp2 = h;
}

// p(t) = Σ c[i] tⁱ by Horner.
template <int N>
double evaluate(const double (&c)[N + 1], double t) {
  double v = c[N];
  for (int i = N - 1; i >= 0; --i) v = v * t + c[i];
  return v;
}

// The root of p in the bracket [lo, hi] where p changes sign (p(lo) = plo, p(hi) = phi):
// Laguerre's method from the regula falsi point
// (cubically convergent, and fast from far away, unlike Newton on a quintic), safeguarded by
// bisection whenever a step leaves the bracket. It ends after a relative step ≤ tol: the error
// after it is then about tol³ (cubic convergence).
template <int N>
double bracketed_root(const double (&c)[N + 1], double lo, double hi, double plo, double phi, double tol) {
  double t = lo + (hi - lo) * (plo / (plo - phi));  // regula falsi start
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    double p, dp, hdp2;
    horner<N>(c, t, &p, &dp, &hdp2);
    if (p == 0.0) return t;
    if ((p < 0.0) == (plo < 0.0)) lo = t, plo = p; else hi = t;
    // t − N p / (p' ± √((N−1)((N−1)p'² − N p p''))), the sign that makes the step smallest.
    const double disc = (N - 1) * ((N - 1) * dp * dp - 2.0 * N * p * hdp2);
    const double den = disc >= 0.0 ? dp + std::copysign(std::sqrt(disc), dp) : N * dp;  // else Newton
    double next = t - N * p / den;
    // Converged (checked before the safeguard: at the root, rounding may point either way).
    if (std::abs(next - t) <= tol * std::abs(t) + 1e-300) return next;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // also catches 0/0 and NaN
    if (next == lo || next == hi) return next;
    t = next;
  }
  return t;
}

// The real roots of Σ c[i] tⁱ (c[N] ≠ 0) in (−bound, bound), ascending; returns their count.
// Top: the roots themselves (error about 1e-15; callers polish the solution afterwards); the
// derivatives' roots (Top = false) only bracket and need less (about 1e-9).
template <int N, bool Top = true>
int real_roots_in(const double (&c)[N + 1], double bound, double* roots) {
  if constexpr (N == 3 && !Top) {  // only ever inflection points: closed form
    // Viète / Cardano on t³ + a t² + b t + d, then one Newton step each.
    const double a = c[2] / c[3], b = c[1] / c[3], d = c[0] / c[3];
    const double Q = (a * a - 3.0 * b) / 9.0, R = (2.0 * a * a * a - 9.0 * a * b + 27.0 * d) / 54.0;
    const double Q3 = Q * Q * Q;
    double r[3];
    int m;
    if (R * R < Q3) {
      const double theta = std::acos(std::clamp(R / std::sqrt(Q3), -1.0, 1.0));
      const double s = -2.0 * std::sqrt(Q), tp = 2.0943951023931957;  // 2π/3
      r[0] = s * std::cos(theta / 3.0) - a / 3.0;
      r[1] = s * std::cos(theta / 3.0 + tp) - a / 3.0;
      r[2] = s * std::cos(theta / 3.0 - tp) - a / 3.0;
      m = 3;
    } else {
      const double A = -std::copysign(std::cbrt(std::abs(R) + std::sqrt(R * R - Q3)), R);
      r[0] = A + (A != 0.0 ? Q / A : 0.0) - a / 3.0;
      m = 1;
    }
    for (int i = 0; i < m; ++i) {
      double p, dp, hdp2;
      horner<3>(c, r[i], &p, &dp, &hdp2);
      if (dp != 0.0 && std::abs(p / dp) < 1e-3 * (1.0 + std::abs(r[i]))) r[i] -= p / dp;
    }
    if (m == 3) {  // sort three
      if (r[0] > r[1]) std::swap(r[0], r[1]);
      if (r[1] > r[2]) std::swap(r[1], r[2]);
      if (r[0] > r[1]) std::swap(r[0], r[1]);
    }
    int n = 0;
    for (int i = 0; i < m; ++i)
      if (std::abs(r[i]) < bound) roots[n++] = r[i];
    return n;
  } else if constexpr (N == 2) {
    const double disc = c[1] * c[1] - 4.0 * c[2] * c[0];
    if (!(disc >= 0.0)) return 0;
    const double q = -0.5 * (c[1] + std::copysign(std::sqrt(disc), c[1]));
    double r0 = q / c[2], r1 = q != 0.0 ? c[0] / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    int n = 0;
    if (std::abs(r0) < bound) roots[n++] = r0;
    if (std::abs(r1) < bound) roots[n++] = r1;
    return n;
  } else {
    static_assert(N >= 2, "degree 2 or more");
    double d[N];
    for (int i = 1; i <= N; ++i) d[i - 1] = i * c[i];
    double crit[N + 1];
    crit[0] = -bound;
    const int nc = real_roots_in<N - 1, false>(d, bound, crit + 1);
    crit[nc + 1] = bound;
    int n = 0;
    double plo = evaluate<N>(c, crit[0]);
    for (int i = 0; i <= nc; ++i) {
      const double phi = evaluate<N>(c, crit[i + 1]);
      if (plo == 0.0) {
        if (n == 0 || roots[n - 1] != crit[i]) roots[n++] = crit[i];
      } else if ((plo < 0.0) != (phi < 0.0) && phi != 0.0) {
        roots[n++] = bracketed_root<N>(c, crit[i], crit[i + 1], plo, phi, Top ? 1e-5 : 1e-3);
      }
      plo = phi;
    }
    if (plo == 0.0 && crit[nc + 1] != -bound) roots[n++] = crit[nc + 1];
    return n;
  }
}

}  // namespace radmatch::poly
