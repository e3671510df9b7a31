// F8 (normalised 8-point F, n ≥ 8): stability on general scenes with λ = 0 for 8 and for more
// points, agreement with a dense SVD least squares, degenerate samples, and a noise measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "solvers/f8.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

// Reference: Hartley normalisation, the dense n×9 system solved by a full SVD, rank 2 by SVD.
Eigen::Matrix3d reference_f8(const std::vector<Eigen::Vector2d>& x1, const std::vector<Eigen::Vector2d>& x2) {
  auto normaliser = [](const std::vector<Eigen::Vector2d>& x) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : x) c += p;
    c /= double(x.size());
    double d = 0.0;
    for (const auto& p : x) d += (p - c).norm();
    const double s = std::sqrt(2.0) * double(x.size()) / d;
    Eigen::Matrix3d T;
    T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
    return T;
  };
  const Eigen::Matrix3d T1 = normaliser(x1), T2 = normaliser(x2);
  Eigen::MatrixXd A(x1.size(), 9);
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d p = T1 * x1[i].homogeneous(), q = T2 * x2[i].homogeneous();
    A.row(i) << q.x() * p.transpose(), q.y() * p.transpose(), q.z() * p.transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd f = svd.matrixV().col(8);
  Eigen::Matrix3d Fn;
  Fn << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  Eigen::JacobiSVD<Eigen::Matrix3d> s3(Fn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = s3.singularValues();
  sv(2) = 0.0;
  const Eigen::Matrix3d F = T2.transpose() * s3.matrixU() * sv.asDiagonal() * s3.matrixV().transpose() * T1;
  return F / F.norm();
}

void run_stability(const char* name, int n_points, int n_instances, uint64_t seed0) {
  StabilityStats stats(name, /*check_lambda=*/false);
  std::vector<TwoViewModel> models;
  double max_det = 0.0;
  for (int i = 0; i < n_instances; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, n_points, 0.0, 0.0, seed0 + i);
    radmatch::f8(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    for (const auto& m : models) max_det = std::max(max_det, std::abs(m.M.determinant()));
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LT(max_det, 1e-12);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

}  // namespace

TEST(SolverF8, StableGeneral8Points) { run_stability("f8", 8, 10000, 1000000); }
TEST(SolverF8, StableGeneral30Points) { run_stability("f8-n30", 30, 2000, 4000000); }

TEST(SolverF8, AgreesWithDenseLeastSquaresOnNoisyData) {
  std::vector<TwoViewModel> models;
  double worst = 0.0;
  for (int i = 0; i < 300; ++i) {
    const int n = 8 + i % 60;
    const Instance inst = make_instance(SceneType::General, Truth::F, n, 0.0, 0.0, 6000 + i, /*noise_px=*/1.0);
    ASSERT_EQ(radmatch::f8(inst.x1, inst.x2, &models), 1);
    worst = std::max(worst, matrix_relative_error(models[0].M, reference_f8(inst.x1, inst.x2)));
  }
  std::printf("f8 vs dense SVD least squares (sigma = 1 px, 8-67 points): max difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-8);
}

TEST(SolverF8, DegenerateSamples) {
  std::vector<TwoViewModel> models;
  // All points on a plane: rank 6, so no unique solution.
  for (int n : {8, 9, 30}) {
    for (int i = 0; i < 100; ++i) {
      const Instance inst = make_instance(SceneType::Plane, Truth::F, n, 0.0, 0.0, 9000 + i);
      radmatch::f8(inst.x1, inst.x2, &models);
      EXPECT_TRUE(all_finite(models));
      EXPECT_TRUE(models.empty()) << n << " points on a plane, seed " << 9000 + i;
    }
  }
  const Instance inst = make_instance(SceneType::General, Truth::F, 8, 0.0, 0.0, 77);
  {  // a repeated correspondence leaves rank 7
    auto a = inst.x1, b = inst.x2;
    a[7] = a[3];
    b[7] = b[3];
    EXPECT_EQ(radmatch::f8(a, b, &models), 0);
  }
  {  // all points collinear in each image
    auto a = inst.x1, b = inst.x2;
    for (int k = 2; k < 8; ++k) {
      a[k] = a[0] + 0.3 * k * (a[1] - a[0]);
      b[k] = b[0] + (0.2 * k - 0.1) * (b[1] - b[0]);
    }
    radmatch::f8(a, b, &models);
    EXPECT_TRUE(all_finite(models));
  }
  {  // one point repeated everywhere; too few points
    std::vector<Eigen::Vector2d> a(12, inst.x1[0]), b(12, inst.x2[0]);
    EXPECT_EQ(radmatch::f8(a, b, &models), 0);
    std::vector<Eigen::Vector2d> c(inst.x1.begin(), inst.x1.begin() + 7), d(inst.x2.begin(), inst.x2.begin() + 7);
    EXPECT_EQ(radmatch::f8(c, d, &models), 0);
    EXPECT_TRUE(models.empty());
  }
}

TEST(SolverF8, NoisyMeasurement) {
  std::vector<TwoViewModel> models;
  for (int n : {8, 100}) {
    std::vector<double> errors;
    for (int i = 0; i < 1000; ++i) {
      const Instance inst = make_instance(SceneType::General, Truth::F, n, 0.0, 0.0, 3000000 + i, /*noise_px=*/0.5);
      radmatch::f8(inst.x1, inst.x2, &models);
      double best = INFINITY;
      for (const auto& m : models) best = std::min(best, matrix_relative_error(m.M, inst.M));
      errors.push_back(best);
    }
    std::printf("f8 noisy (sigma = 0.5 px, lambda = 0, %d points): median relative matrix error %.3e over 1000\n",
                n, median(errors));
  }
}
