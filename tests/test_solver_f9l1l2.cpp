// f9l1l2 (issue 3): noise-free stability, degenerate samples, noisy measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "solvers/f9l1l2.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using radmatch::testing::Instance;
using radmatch::testing::make_instance;
using radmatch::testing::StabilityStats;
using radmatch::testing::Truth;
using radmatch::testing::all_finite;

namespace {

int solve(const std::vector<Eigen::Vector2d>& x1, const std::vector<Eigen::Vector2d>& x2,
          std::vector<TwoViewModel>* models) {
  return radmatch::f9l1l2(x1, x2, models);
}

}  // namespace

// 10,000 general scenes, λ1 and λ2 independently uniform in [−0.7, 0], exact correspondences.
TEST(SolverF9l1l2, NoiseFreeStability) {
  std::mt19937_64 rng(20240901);
  std::uniform_real_distribution<double> lambda(-0.7, 0.0);
  StabilityStats stats("f9l1l2");
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 10000; ++i) {
    const double l1 = lambda(rng), l2 = lambda(rng);
    const Instance inst = make_instance(SceneType::General, Truth::F, 9, l1, l2, 1000 + i);
    const int n = solve(inst.x1, inst.x2, &models);
    ASSERT_EQ(n, static_cast<int>(models.size()));
    ASSERT_LE(n, 24);
    stats.add(models, inst);
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_lambda_error(), -8.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -8.0);
  EXPECT_LE(stats.failure_rate(), 0.02);
}

// Every returned solution satisfies the nine epipolar constraints it was computed from.
TEST(SolverF9l1l2, SolutionsSatisfyTheConstraints) {
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 50; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 9, -0.3, -0.1, 77 + i);
    solve(inst.x1, inst.x2, &models);
    for (const auto& m : models) {
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
      EXPECT_NEAR(m.M.determinant(), 0.0, 1e-12);
      for (int k = 0; k < 9; ++k) {
        const Eigen::Vector3d p1(inst.x1[k].x(), inst.x1[k].y(), 1.0 + m.lambda1 * inst.x1[k].squaredNorm());
        const Eigen::Vector3d p2(inst.x2[k].x(), inst.x2[k].y(), 1.0 + m.lambda2 * inst.x2[k].squaredNorm());
        EXPECT_NEAR(p2.dot(m.M * p1) / (p1.norm() * p2.norm()), 0.0, 1e-7);
      }
    }
  }
}

TEST(SolverF9l1l2, DegenerateSamplesGiveNoNaN) {
  std::vector<TwoViewModel> models;
  const Instance base = make_instance(SceneType::General, Truth::F, 9, -0.2, -0.4, 5);

  // Non-finite input (too few points: tests/test_solver_contract.cpp).
  auto nan1 = base.x1;
  nan1[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve(nan1, base.x2, &models), 0);

  // A repeated correspondence.
  auto r1 = base.x1, r2 = base.x2;
  r1[4] = r1[0];
  r2[4] = r2[0];
  solve(r1, r2, &models);
  EXPECT_TRUE(all_finite(models));

  // All points at the same place, all at the origin.
  std::vector<Eigen::Vector2d> same(9, Eigen::Vector2d(0.3, -0.2)), zero(9, Eigen::Vector2d::Zero());
  EXPECT_EQ(solve(same, same, &models), 0);
  EXPECT_EQ(solve(zero, zero, &models), 0);

  // Collinear points in both images.
  std::vector<Eigen::Vector2d> l1, l2;
  for (int k = 0; k < 9; ++k) {
    l1.emplace_back(-0.8 + 0.2 * k, 0.1 + 0.05 * k);
    l2.emplace_back(-0.7 + 0.17 * k, -0.3 + 0.02 * k);
  }
  solve(l1, l2, &models);
  EXPECT_TRUE(all_finite(models));
  // Collinear through the distortion centre.
  for (int k = 0; k < 9; ++k) {
    l1[k] = Eigen::Vector2d(-0.8 + 0.2 * k, -0.4 + 0.1 * k);
    l2[k] = Eigen::Vector2d(0.5 - 0.1 * k, 0.0);
  }
  solve(l1, l2, &models);
  EXPECT_TRUE(all_finite(models));

  // All points on a plane: F is not determined (a family of solutions).
  int with_solutions = 0;
  for (int i = 0; i < 200; ++i) {
    const Instance plane = make_instance(SceneType::Plane, Truth::F, 9, -0.3, -0.1, 300 + i);
    if (solve(plane.x1, plane.x2, &models) > 0) ++with_solutions;
    EXPECT_TRUE(all_finite(models));
  }
  std::printf("plane scenes: %d of 200 samples returned (finite) solutions\n", with_solutions);
}

// σ = 0.5 px, λ1 = −0.2, λ2 = −0.4, 1,000 minimal samples: the solution closest to the truth.
TEST(SolverF9l1l2, NoisyMeasurement) {
  const double l1 = -0.2, l2 = -0.4;
  StabilityStats stats("f9l1l2-n");
  std::vector<double> e1, e2;
  std::vector<TwoViewModel> models;
  int empty = 0;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 9, l1, l2, 50000 + i, 0.5);
    solve(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    double best = std::numeric_limits<double>::infinity(), b1 = best, b2 = best;
    for (const auto& m : models) {
      const double d1 = std::abs(m.lambda1 - l1) / std::abs(l1), d2 = std::abs(m.lambda2 - l2) / std::abs(l2);
      if (std::max(d1, d2) < best) {
        best = std::max(d1, d2);
        b1 = d1;
        b2 = d2;
      }
    }
    if (models.empty()) {
      ++empty;
      continue;
    }
    e1.push_back(b1);
    e2.push_back(b2);
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  std::printf("noisy (sigma 0.5 px, l1 -0.2, l2 -0.4, 1000 samples, %d without solutions): "
              "median relative error lambda1 %.4f, lambda2 %.4f\n",
              empty, radmatch::testing::median(e1), radmatch::testing::median(e2));
  EXPECT_EQ(stats.nan_solutions(), 0);
}
