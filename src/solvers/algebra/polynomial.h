// Real roots of low-degree polynomials, for the minimal solvers.
#pragma once

namespace radmatch::poly {

// Real roots of a x² + b x + c = 0 (a may be 0). Returns their count (0, 1 or 2); a double
// root is returned twice. Uses the cancellation-free form q = −(b + sign(b)√Δ)/2.
int solve_quadratic(double a, double b, double c, double roots[2]);

// Real roots of c3 x³ + c2 x² + c1 x + c0 = 0 (falls back to the quadratic when c3 is 0).
// Closed form (trigonometric for three real roots, Cardano for one), each root polished by
// Newton steps on the original polynomial. Returns the count (0–3).
int solve_cubic(double c3, double c2, double c1, double c0, double roots[3]);

}  // namespace radmatch::poly
