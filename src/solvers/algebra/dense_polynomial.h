// Dense polynomials in four variables (x0, x1, x2, x3) of total degree ≤ D: the coefficient
// vector over all monomials of degree ≤ D, graded (degree 0 first) and within a degree
// lexicographic with x0 first. For building a solver's polynomial system from matrices of
// polynomials (e6l: the 11 equations of det E = 0 and the trace constraint) and evaluating it
// with its gradient in the Newton polish.
#pragma once

#include <algorithm>
#include <array>

namespace radmatch::poly {

template <int D>
struct MonomialTable4 {
  static constexpr int kCount = (D + 1) * (D + 2) * (D + 3) * (D + 4) / 24;  // C(D + 4, 4)
  unsigned char exp[kCount][4] = {};
  short idx[D + 1][D + 1][D + 1][D + 1] = {};
  int upto[D + 1] = {};  // monomials of degree ≤ d are the first upto[d]
};

template <int D>
constexpr MonomialTable4<D> make_monomial_table4() {
  MonomialTable4<D> t;
  for (int a = 0; a <= D; ++a)
    for (int b = 0; b <= D; ++b)
      for (int c = 0; c <= D; ++c)
        for (int d = 0; d <= D; ++d) t.idx[a][b][c][d] = -1;
  int n = 0;
  for (int deg = 0; deg <= D; ++deg) {
    for (int a = deg; a >= 0; --a)
      for (int b = deg - a; b >= 0; --b)
        for (int c = deg - a - b; c >= 0; --c) {
          const int d = deg - a - b - c;
          t.exp[n][0] = static_cast<unsigned char>(a);
          t.exp[n][1] = static_cast<unsigned char>(b);
          t.exp[n][2] = static_cast<unsigned char>(c);
          t.exp[n][3] = static_cast<unsigned char>(d);
          t.idx[a][b][c][d] = static_cast<short>(n++);
        }
    t.upto[deg] = n;
  }
  return t;
}

template <int D>
inline constexpr MonomialTable4<D> kMonomialTable4 = make_monomial_table4<D>();

template <int D>
struct DensePoly4 {
  static constexpr const MonomialTable4<D>& table() { return kMonomialTable4<D>; }
  static constexpr int kMonomials = MonomialTable4<D>::kCount;
  // The index of x0^a x1^b x2^c x3^d (a + b + c + d ≤ D).
  static int monomial(int a, int b, int c, int d) { return kMonomialTable4<D>.idx[a][b][c][d]; }
  // x_v.
  static DensePoly4 variable(int v) {
    DensePoly4 p;
    p.deg = 1;
    p.c[monomial(v == 0, v == 1, v == 2, v == 3)] = 1.0;
    return p;
  }

  std::array<double, kMonomials> c{};
  int deg = 0;  // an upper bound of the degree: coefficients beyond upto[deg] are zero
};

// out += s · p · q (deg p + deg q ≤ D).
template <int D>
void mul_add(DensePoly4<D>& out, const DensePoly4<D>& p, const DensePoly4<D>& q, double s) {
  constexpr const auto& t = kMonomialTable4<D>;
  const int np = t.upto[p.deg], nq = t.upto[q.deg];
  for (int i = 0; i < np; ++i) {
    if (p.c[i] == 0.0) continue;
    const double pi = s * p.c[i];
    const unsigned char* ei = t.exp[i];
    for (int j = 0; j < nq; ++j) {
      if (q.c[j] == 0.0) continue;
      const unsigned char* ej = t.exp[j];
      out.c[t.idx[ei[0] + ej[0]][ei[1] + ej[1]][ei[2] + ej[2]][ei[3] + ej[3]]] += pi * q.c[j];
    }
  }
  out.deg = std::max(out.deg, p.deg + q.deg);
}

// out += s · p.
template <int D>
void add(DensePoly4<D>& out, const DensePoly4<D>& p, double s) {
  for (int i = 0; i < kMonomialTable4<D>.upto[p.deg]; ++i) out.c[i] += s * p.c[i];
  out.deg = std::max(out.deg, p.deg);
}

// Values of all monomials of degree ≤ D at x, and their partial derivatives.
template <int D>
struct MonomialValues4 {
  std::array<double, MonomialTable4<D>::kCount> v;
  std::array<std::array<double, MonomialTable4<D>::kCount>, 4> d;
};

template <int D>
void monomial_values(const double x[4], MonomialValues4<D>& mv) {
  constexpr const auto& t = kMonomialTable4<D>;
  double pw[4][D + 1];
  for (int k = 0; k < 4; ++k) {
    pw[k][0] = 1.0;
    for (int e = 1; e <= D; ++e) pw[k][e] = pw[k][e - 1] * x[k];
  }
  for (int i = 0; i < MonomialTable4<D>::kCount; ++i) {
    const unsigned char* e = t.exp[i];
    mv.v[i] = pw[0][e[0]] * pw[1][e[1]] * pw[2][e[2]] * pw[3][e[3]];
    for (int k = 0; k < 4; ++k) {
      if (e[k] == 0) {
        mv.d[k][i] = 0.0;
        continue;
      }
      double p = e[k];
      for (int q = 0; q < 4; ++q) p *= pw[q][q == k ? e[q] - 1 : e[q]];
      mv.d[k][i] = p;
    }
  }
}

}  // namespace radmatch::poly
