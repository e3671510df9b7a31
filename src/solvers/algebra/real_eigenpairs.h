// Real eigenpairs of an action matrix, when only the few real ones of many matter: the
// eigenvalues from the Hessenberg form by Francis QR without Schur vectors, and for each
// (nearly) real one in range its eigenvector by one step of inverse iteration on the Hessenberg
// matrix — cheaper than a full eigen-decomposition. Eigenvectors are returned in the Hessenberg
// basis: v = Q y, so a readout W v of some basis monomials is (W Q) y (to_hessenberg_basis).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <utility>

namespace radmatch::algebra {

template <int N>
class RealEigenpairs {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  // False if the QR iteration did not converge.
  bool compute(const Matrix& A) {
    hess_.compute(A);
    H_ = hess_.matrixH();
    Eigen::RealSchur<Matrix> schur;
    schur.computeFromHessenberg(H_, Matrix::Zero(), false);
    if (schur.info() != Eigen::Success) return false;
    T_ = schur.matrixT();
    return true;
  }

  // Real parts of the eigenvalues that are real or nearly so, |Im| ≤ imag_tol (1 + |Re|) (a
  // complex pair counts once: inaccurate real roots may come out as such a pair; the caller's
  // polish decides later), and whose real part is within max_abs. Returns their count.
  int near_real_eigenvalues(double max_abs, double imag_tol, std::array<double, N>* out) const {
    int n = 0;
    for (int i = 0; i < N;) {
      double re, im = 0.0;
      if (i == N - 1 || T_(i + 1, i) == 0.0) {
        re = T_(i, i);
        i += 1;
      } else {
        const double p = 0.5 * (T_(i, i) - T_(i + 1, i + 1));
        const double z = p * p + T_(i + 1, i) * T_(i, i + 1);
        re = T_(i + 1, i + 1) + p;
        im = std::sqrt(std::abs(z));
        if (z >= 0.0) {  // a real pair left in a 2×2 block
          if (std::abs(re - im) <= max_abs) (*out)[n++] = re - im;
          im = 0.0;
          re += std::sqrt(z);
        }
        i += 2;
      }
      if (std::abs(im) <= imag_tol * (1.0 + std::abs(re)) && std::abs(re) <= max_abs) (*out)[n++] = re;
    }
    return n;
  }

  // A unit null vector of H − μI for an (approximate) eigenvalue μ, in the Hessenberg basis:
  // one step of inverse iteration, (H − μI) y = 1, by Gaussian elimination with partial
  // pivoting (O(N²) on a Hessenberg matrix).
  Vector hessenberg_eigenvector(double mu) const {
    std::array<std::array<double, N>, N> A;  // row-major copy of H − μI
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) A[i][k] = H_(i, k) - (i == k ? mu : 0.0);
    Vector y = Vector::Ones();
    const double tiny = 1e-15 * (1.0 + H_.cwiseAbs().maxCoeff() + std::abs(mu));
    for (int j = 0; j + 1 < N; ++j) {
      if (std::abs(A[j + 1][j]) > std::abs(A[j][j])) {
        std::swap(A[j], A[j + 1]);
        std::swap(y(j), y(j + 1));
      }
      if (std::abs(A[j][j]) < tiny) A[j][j] = tiny;
      const double f = A[j + 1][j] / A[j][j];
      if (f != 0.0) {
        for (int k = j + 1; k < N; ++k) A[j + 1][k] -= f * A[j][k];
        y(j + 1) -= f * y(j);
      }
    }
    if (std::abs(A[N - 1][N - 1]) < tiny) A[N - 1][N - 1] = tiny;
    for (int i = N - 1; i >= 0; --i) {
      double acc = y(i);
      for (int k = i + 1; k < N; ++k) acc -= A[i][k] * y(k);
      y(i) = acc / A[i][i];
    }
    return y / y.norm();
  }

  // W ← W Q with A = Q H Qᵀ: a readout of eigenvectors of A becomes one of those of H.
  template <class Readout>
  void to_hessenberg_basis(Readout* W) const {
    W->applyOnTheRight(hess_.matrixQ());
  }

 private:
  Eigen::HessenbergDecomposition<Matrix> hess_;
  Matrix H_, T_;
};

}  // namespace radmatch::algebra
