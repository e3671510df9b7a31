// The small fixed-size linear-algebra kernels the solvers share: eigenvalues (Hessenberg + hqr,
// and hqr alone on a Hessenberg matrix) against Eigen::EigenSolver, the Gauss–Jordan null spaces, and Givens least squares.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <random>

#include "solvers/algebra/eigenvalues.h"
#include "solvers/algebra/givens.h"
#include "solvers/algebra/null_space.h"

using namespace radmatch::linalg;

namespace {

// The largest distance from one of (wr, wi) to the nearest of Eigen::EigenSolver's eigenvalues
// of M, relative to ‖M‖.
template <int N>
double eigenvalue_error(const Eigen::Matrix<double, N, N>& M, const double* wr, const double* wi) {
  const Eigen::EigenSolver<Eigen::Matrix<double, N, N>> es(M, false);
  double worst = 0.0;
  for (int i = 0; i < N; ++i) {
    double best = INFINITY;
    for (int j = 0; j < N; ++j) best = std::min(best, std::abs(std::complex<double>(wr[i], wi[i]) - es.eigenvalues()(j)));
    worst = std::max(worst, best / M.norm());
  }
  return worst;
}

}  // namespace

TEST(Linalg, EigenvaluesMatchEigen) {
  using M9 = Eigen::Matrix<double, 9, 9>;
  std::srand(11);
  double worst = 0.0;
  for (int t = 0; t < 5000; ++t) {
    M9 M = M9::Random();
    if (t % 4 == 1) M = M * (Eigen::Matrix<double, 9, 1>::Random() * 1e3).asDiagonal();  // badly scaled
    if (t % 4 == 2) {  // exactly singular, with a zero diagonal entry
      M.row(3).setZero();
      M(5, 5) = 0.0;
    }
    if (t % 4 == 3) M = M.triangularView<Eigen::Upper>();  // already deflated
    double wr[9], wi[9];
    ASSERT_TRUE(eigenvalues<9>(M, wr, wi)) << t;
    worst = std::max(worst, eigenvalue_error<9>(M, wr, wi));
  }
  EXPECT_LT(worst, 1e-10);
  Eigen::Matrix<double, 9, 9> bad = Eigen::Matrix<double, 9, 9>::Identity();
  bad(2, 3) = NAN;
  double wr[9], wi[9];
  EXPECT_FALSE(eigenvalues<9>(bad, wr, wi));
}

// The hqr entry point for a matrix already in Hessenberg form (e6l's 56 × 56 action matrices go
// through Eigen's Hessenberg reduction): the same eigenvalues as Eigen::EigenSolver, and entries
// below the subdiagonal (Eigen's Householder vectors, if given the packed matrix) are ignored.
TEST(Linalg, HessenbergEigenvaluesMatchEigen) {
  using M56 = Eigen::Matrix<double, 56, 56>;
  std::srand(13);
  double worst = 0.0;
  for (int t = 0; t < 40; ++t) {
    M56 M = M56::Random();
    if (t % 2 == 1) M = M * (Eigen::Matrix<double, 56, 1>::Random() * 1e2).asDiagonal();
    M56 H = Eigen::HessenbergDecomposition<M56>(M).matrixH();
    for (int j = 0; j < 56; ++j)
      for (int i = j + 2; i < 56; ++i) H(i, j) = 7.0;  // garbage below the subdiagonal
    double wr[56], wi[56];
    ASSERT_TRUE(hessenberg_eigenvalues<56>(H, wr, wi)) << t;
    worst = std::max(worst, eigenvalue_error<56>(M, wr, wi));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Linalg, NullSpaces) {
  std::srand(12);
  for (int t = 0; t < 1000; ++t) {
    const Eigen::Matrix<double, 6, 8> A = Eigen::Matrix<double, 6, 8>::Random();
    Eigen::Matrix<double, 8, 2> N;
    ASSERT_TRUE((null_space<6, 8>(A, &N, 1e-12)));
    EXPECT_LT((A * N).norm(), 1e-12 * N.norm());
    EXPECT_EQ((Eigen::FullPivLU<Eigen::Matrix<double, 8, 2>>(N).rank()), 2);

    Eigen::Matrix<double, 7, 7> S = Eigen::Matrix<double, 7, 7>::Random();
    S.col(4) = 0.3 * S.col(1) - 2.0 * S.col(6);  // rank 6
    Eigen::Matrix<double, 7, 1> v;
    ASSERT_TRUE(null_vector_singular<7>(S, &v, 1e-12));
    EXPECT_NEAR(v.norm(), 1.0, 1e-14);
    EXPECT_LT((S * v).norm(), 1e-12);
  }
  Eigen::Matrix<double, 6, 8> low = Eigen::Matrix<double, 6, 8>::Random();
  low.row(5) = low.row(2);
  Eigen::Matrix<double, 8, 2> N;
  EXPECT_FALSE((null_space<6, 8>(low, &N, 1e-10)));
  Eigen::Matrix<double, 7, 7> two = Eigen::Matrix<double, 7, 7>::Random();
  two.col(0) = two.col(1);
  two.col(2) = two.col(3);
  Eigen::Matrix<double, 7, 1> v;
  EXPECT_FALSE(null_vector_singular<7>(two, &v, 1e-10));
}

TEST(Linalg, GivensLeastSquares) {
  std::srand(13);
  const Eigen::Matrix<double, 12, 4> A = Eigen::Matrix<double, 12, 4>::Random();
  const Eigen::Matrix<double, 12, 1> b = Eigen::Matrix<double, 12, 1>::Random();
  Eigen::Matrix<double, 4, 5> R = Eigen::Matrix<double, 4, 5>::Zero();
  for (int i = 0; i < 12; ++i) {
    Eigen::Matrix<double, 1, 5> row;
    row << A.row(i), b(i);
    givens_fold<4, 5>(R, row);
  }
  const Eigen::Vector4d x = R.leftCols<4>().triangularView<Eigen::Upper>().solve(R.col(4));
  const Eigen::Vector4d ref = A.colPivHouseholderQr().solve(b);
  EXPECT_LT((x - ref).norm(), 1e-12);
  EXPECT_LT((R.leftCols<4>().transpose() * R.leftCols<4>() - A.transpose() * A).norm(), 1e-12);
}
