#include "solvers/algebra/polynomial.h"

#include <cmath>
#include <numbers>

namespace radmatch::poly {

int solve_quadratic(double a, double b, double c, double roots[2]) {
  if (a == 0.0) {
    if (b == 0.0) return 0;
    roots[0] = -c / b;
    return std::isfinite(roots[0]) ? 1 : 0;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) {  // b = 0 and c = 0: a double root at 0
    roots[0] = roots[1] = 0.0;
    return 2;
  }
  roots[0] = q / a;
  roots[1] = c / q;
  return 2;
}

namespace {

// Newton steps on the monic cubic x³ + b x² + c x + d; keeps the best iterate.
double polish_cubic(double x, double b, double c, double d) {
  for (int it = 0; it < 3; ++it) {
    const double f = ((x + b) * x + c) * x + d;
    const double df = (3.0 * x + 2.0 * b) * x + c;
    if (df == 0.0) break;
    const double step = f / df;
    const double nx = x - step;
    if (!std::isfinite(nx)) break;
    const double nf = ((nx + b) * nx + c) * nx + d;
    if (std::abs(nf) > std::abs(f)) break;
    x = nx;
    if (std::abs(step) <= 1e-16 * std::abs(x)) break;
  }
  return x;
}

}  // namespace

int solve_cubic(double c3, double c2, double c1, double c0, double roots[3]) {
  if (c3 == 0.0) return solve_quadratic(c2, c1, c0, roots);
  const double b = c2 / c3, c = c1 / c3, d = c0 / c3;
  if (!std::isfinite(b) || !std::isfinite(c) || !std::isfinite(d)) return solve_quadratic(c2, c1, c0, roots);
  // Depressed cubic t³ + p t + q = 0 with x = t − b/3.
  const double b3 = b / 3.0;
  const double p = c - b * b3;
  const double q = (2.0 * b3 * b3 - c) * b3 + d;
  const double half_q = 0.5 * q, third_p = p / 3.0;
  const double disc = half_q * half_q + third_p * third_p * third_p;
  int n = 0;
  if (disc > 0.0) {
    // One real root; u³ = −q/2 − sign(q)√disc avoids cancellation, t = u − p/(3u).
    const double u = std::cbrt(-half_q - std::copysign(std::sqrt(disc), half_q));
    roots[n++] = (u != 0.0 ? u - third_p / u : 0.0) - b3;
  } else if (third_p == 0.0) {  // p = q = 0: a triple root
    roots[n++] = -b3;
  } else {
    // Three real roots: t_k = 2√(−p/3) cos(φ/3 − 2πk/3), cos φ = (−q/2) / (−p/3)^{3/2}.
    const double m = std::sqrt(-third_p);
    double cos_phi = -half_q / (m * m * m);
    cos_phi = std::fmax(-1.0, std::fmin(1.0, cos_phi));
    const double phi = std::acos(cos_phi) / 3.0;
    for (int k = 0; k < 3; ++k) roots[n++] = 2.0 * m * std::cos(phi - 2.0 * std::numbers::pi * k / 3.0) - b3;
  }
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    const double r = polish_cubic(roots[i], b, c, d);
    if (std::isfinite(r)) roots[kept++] = r;
  }
  return kept;
}

}  // namespace radmatch::poly
