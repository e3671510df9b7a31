// The small fixed-size linear-algebra kernels the solvers share: eigenvalues (Hessenberg + hqr)
// against Eigen::EigenSolver, the Gauss–Jordan null spaces, and Givens least squares.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <random>

#include "solvers/algebra/eigenvalues.h"
#include "solvers/algebra/givens.h"
#include "solvers/algebra/null_space.h"

using namespace radmatch::linalg;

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
    const Eigen::EigenSolver<M9> es(M, false);
    for (int i = 0; i < 9; ++i) {
      double best = INFINITY;
      for (int j = 0; j < 9; ++j) best = std::min(best, std::abs(std::complex<double>(wr[i], wi[i]) - es.eigenvalues()(j)));
      worst = std::max(worst, best / M.norm());
    }
  }
  EXPECT_LT(worst, 1e-10);
  Eigen::Matrix<double, 9, 9> bad = Eigen::Matrix<double, 9, 9>::Identity();
  bad(2, 3) = NAN;
  double wr[9], wi[9];
  EXPECT_FALSE(eigenvalues<9>(bad, wr, wi));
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
