// F9λ (Fitzgibbon 2001): stability on general scenes with one shared λ, the least-squares form,
// degenerate samples and a printed noise measurement (issue 3).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "solvers/f9l.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

// Every returned model satisfies the constraints it was built from, up to rounding.
double max_epipolar_residual(const TwoViewModel& m, const Instance& inst) {
  double worst = 0.0;
  for (size_t i = 0; i < inst.x1.size(); ++i) {
    const Eigen::Vector3d p1 = radmatch::lift(inst.x1[i], m.lambda1).normalized();
    const Eigen::Vector3d p2 = radmatch::lift(inst.x2[i], m.lambda2).normalized();
    worst = std::max(worst, std::abs(p2.dot(m.M * p1)));
  }
  return worst;
}

StabilityStats run_stability(const char* name, int n_points, int instances, uint64_t seed0) {
  std::mt19937_64 rng(seed0);
  std::uniform_real_distribution<double> lambda_dist(-0.7, 0.0);
  StabilityStats stats(name);
  std::vector<TwoViewModel> models;
  for (int k = 0; k < instances; ++k) {
    const double lambda = lambda_dist(rng);
    const Instance inst = make_instance(SceneType::General, Truth::F, n_points, lambda, lambda, seed0 + k);
    radmatch::f9l(inst.x1, inst.x2, &models);
    stats.add(models, inst);
  }
  return stats;
}

}  // namespace

TEST(F9l, StabilityMinimalGeneralScenes) {
  const StabilityStats stats = run_stability("f9l", 9, 10000, 1000);
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
  EXPECT_LE(stats.mean_solutions(), 6.0);
}

TEST(F9l, StabilityLeastSquaresGeneralScenes) {
  const StabilityStats stats = run_stability("f9l-n30", 30, 2000, 500000);
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

TEST(F9l, SolutionsAreRankTwoUnitNormAndSatisfyTheSample) {
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 9, -0.25, -0.25, seed);
    const int n = radmatch::f9l(inst.x1, inst.x2, &models);
    ASSERT_EQ(n, static_cast<int>(models.size()));
    ASSERT_GE(n, 1);
    ASSERT_LE(n, 6);
    for (const auto& m : models) {
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
      EXPECT_NEAR(m.M.determinant(), 0.0, 1e-12);
      EXPECT_EQ(m.lambda1, m.lambda2);
      EXPECT_LE(std::abs(m.lambda1), 10.0);
    }
    // The true solution is exact; spurious ones are exact only before the rank-2 truncation.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : models) best = std::min(best, max_epipolar_residual(m, inst));
    EXPECT_LT(best, 1e-10);
  }
}

TEST(F9l, PinholeDataWithLambdaExactlyZero) {
  // λ = 0 makes D1 singular: the solver must shift and still find λ = 0.
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 9, 0.0, 0.0, seed);
    radmatch::f9l(inst.x1, inst.x2, &models);
    ASSERT_TRUE(all_finite(models));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : models)
      best = std::min(best, std::max(std::abs(m.lambda1), matrix_relative_error(m.M, inst.M)));
    EXPECT_LT(best, 1e-8) << "seed " << seed;
  }
}

// Too few points: tests/test_solver_contract.cpp.

TEST(F9l, DegenerateSamplesGiveNoNaN) {
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    Instance inst = make_instance(SceneType::General, Truth::F, 9, -0.3, -0.3, seed);
    // One point repeated: det(D1 + λD2 + λ²D3) ≡ 0.
    Instance rep = inst;
    rep.x1[8] = rep.x1[0];
    rep.x2[8] = rep.x2[0];
    radmatch::f9l(rep.x1, rep.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // All nine the same point.
    for (int i = 0; i < 9; ++i) rep.x1[i] = inst.x1[0], rep.x2[i] = inst.x2[0];
    EXPECT_EQ(radmatch::f9l(rep.x1, rep.x2, &models), 0);
    // Collinear points in both images.
    Instance lin = inst;
    for (int i = 0; i < 9; ++i) {
      const double t = -0.8 + 0.2 * i;
      lin.x1[i] = Eigen::Vector2d(t, 0.3 * t + 0.1);
      lin.x2[i] = Eigen::Vector2d(0.9 * t - 0.05, -0.4 * t + 0.2);
    }
    radmatch::f9l(lin.x1, lin.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // Collinear in image 1 only.
    lin.x2 = inst.x2;
    radmatch::f9l(lin.x1, lin.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // All points on a plane (F is not determined).
    const Instance plane = make_instance(SceneType::Plane, Truth::F, 9, -0.3, -0.3, seed);
    radmatch::f9l(plane.x1, plane.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // Least squares on a plane, and on points at the centre.
    const Instance plane30 = make_instance(SceneType::Plane, Truth::F, 30, -0.3, -0.3, seed);
    radmatch::f9l(plane30.x1, plane30.x2, &models);
    EXPECT_TRUE(all_finite(models));
    std::vector<Eigen::Vector2d> zeros(9, Eigen::Vector2d::Zero());
    EXPECT_EQ(radmatch::f9l(zeros, zeros, &models), 0);
  }
  // Non-finite input.
  Instance inst = make_instance(SceneType::General, Truth::F, 9, -0.3, -0.3, 3);
  inst.x1[4].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(radmatch::f9l(inst.x1, inst.x2, &models), 0);
  inst.x1[4].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(radmatch::f9l(inst.x1, inst.x2, &models), 0);
}

TEST(F9l, RandomCorrespondencesGiveFiniteModels) {
  // Outlier samples, as RANSAC draws them: any answer, but never NaN or Inf.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<TwoViewModel> models;
  for (int k = 0; k < 20000; ++k) {
    std::vector<Eigen::Vector2d> a(9), b(9);
    for (int i = 0; i < 9; ++i) a[i] = {u(rng), u(rng)}, b[i] = {u(rng), u(rng)};
    const int count = radmatch::f9l(a, b, &models);
    ASSERT_EQ(count, static_cast<int>(models.size()));
    ASSERT_TRUE(all_finite(models)) << "sample " << k;
  }
}

TEST(F9l, NoisyMeasurement) {
  // Not a pass line: σ = 0.5 px, λ = −0.3 shared, the solution closest to the truth in λ.
  constexpr double kLambda = -0.3;
  for (const int n_points : {9, 50}) {
    std::vector<double> rel, abs_err;
    std::vector<TwoViewModel> models;
    int empty = 0;
    for (int k = 0; k < 1000; ++k) {
      const Instance inst =
          make_instance(SceneType::General, Truth::F, n_points, kLambda, kLambda, 900000 + k, 0.5);
      radmatch::f9l(inst.x1, inst.x2, &models);
      ASSERT_TRUE(all_finite(models));
      if (models.empty()) {
        ++empty;
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : models) best = std::min(best, std::abs(m.lambda1 - kLambda));
      abs_err.push_back(best);
      rel.push_back(best / std::abs(kLambda));
    }
    std::printf("f9l noisy (sigma 0.5 px, lambda -0.3, %d points): median |dlambda| %.4g, median "
                "relative %.4g, no solution in %d of 1000\n",
                n_points, median(abs_err), median(rel), empty);
  }
}
