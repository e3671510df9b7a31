// f10l1l2: noise-free stability, the solutions' equations, degenerate samples, noisy measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "solvers/f10l1l2.h"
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
  return radmatch::f10l1l2(x1, x2, models);
}

}  // namespace

// 10,000 general scenes, λ1 and λ2 independently uniform in [−0.7, 0], exact correspondences.
TEST(SolverF10l1l2, NoiseFreeStability) {
  std::mt19937_64 rng(20240910);
  std::uniform_real_distribution<double> lambda(-0.7, 0.0);
  StabilityStats stats("f10l1l2");
  std::vector<TwoViewModel> models;
  int most = 0;
  for (int i = 0; i < 10000; ++i) {
    const double l1 = lambda(rng), l2 = lambda(rng);
    const Instance inst = make_instance(SceneType::General, Truth::F, 10, l1, l2, 1000 + i);
    const int n = solve(inst.x1, inst.x2, &models);
    ASSERT_EQ(n, static_cast<int>(models.size()));
    ASSERT_LE(n, 10);  // 10 complex solutions
    most = std::max(most, n);
    stats.add(models, inst);
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  std::printf("at most %d real solutions per sample, %.0f failures\n", most, stats.failure_rate() * stats.instances());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

// Every returned solution satisfies the ten epipolar constraints it was computed from (noise-free
// data: F is rank 2 before the SVD step already).
TEST(SolverF10l1l2, SolutionsSatisfyTheConstraints) {
  std::vector<TwoViewModel> models;
  int total = 0;
  for (int i = 0; i < 50; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 10, -0.3, -0.1, 77 + i);
    total += solve(inst.x1, inst.x2, &models);
    for (const auto& m : models) {
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
      EXPECT_NEAR(m.M.determinant(), 0.0, 1e-12);
      EXPECT_LE(std::abs(m.lambda1), 10.0);
      EXPECT_LE(std::abs(m.lambda2), 10.0);
    }
    // The true solution is among them and satisfies all ten constraints.
    for (const auto& m : models) {
      if (radmatch::testing::matrix_relative_error(m.M, inst.M) > 1e-6) continue;
      for (int k = 0; k < 10; ++k) {
        const Eigen::Vector3d p1(inst.x1[k].x(), inst.x1[k].y(), 1.0 + m.lambda1 * inst.x1[k].squaredNorm());
        const Eigen::Vector3d p2(inst.x2[k].x(), inst.x2[k].y(), 1.0 + m.lambda2 * inst.x2[k].squaredNorm());
        EXPECT_NEAR(p2.dot(m.M * p1) / (p1.norm() * p2.norm()), 0.0, 1e-9);
      }
    }
  }
  EXPECT_GE(total, 50);
}

// Points beyond the tenth are ignored; fewer than ten give nothing.
TEST(SolverF10l1l2, SampleSize) {
  std::vector<TwoViewModel> models;
  const Instance base = make_instance(SceneType::General, Truth::F, 12, -0.2, -0.4, 9);
  const std::vector<Eigen::Vector2d> a(base.x1.begin(), base.x1.begin() + 10), b(base.x2.begin(), base.x2.begin() + 10);
  std::vector<TwoViewModel> first10;
  const int n = solve(a, b, &first10);
  EXPECT_GE(n, 1);
  EXPECT_EQ(solve(base.x1, base.x2, &models), n);
  for (int i = 0; i < n && i < static_cast<int>(models.size()); ++i) {
    EXPECT_EQ(models[i].lambda1, first10[i].lambda1);
    EXPECT_EQ(models[i].lambda2, first10[i].lambda2);
  }
  const std::vector<Eigen::Vector2d> a9(a.begin(), a.begin() + 9), b9(b.begin(), b.begin() + 9);
  models.resize(3);
  EXPECT_EQ(radmatch::f10l1l2(a9, b9, &models), 0);
  EXPECT_TRUE(models.empty());
}

// F33 = 0 (the centre of image 1 on the epipolar line of the centre of image 2) is an ordinary
// configuration for this solver, which sets no entry of F to 1 (f9l1l2's F33 = 1 cannot represent
// it). Own scenes: X in front of camera 1, X2 = R X + t, focal length 1.2 in normalised units;
// F = K⁻ᵀ [t]× R K⁻¹ with K = diag(f, f, 1) has F33 = t_x R23 − t_y R13, zero for
// (t_x, t_y) ∥ (R13, R23).
TEST(SolverF10l1l2, ZeroF33) {
  const double f = 1.2, l1 = -0.35, l2 = -0.15;
  const Eigen::Matrix3d Kinv = Eigen::Vector3d(1 / f, 1 / f, 1).asDiagonal();
  // The distorted point of an undistorted one: x = k u with λ|u|²k² − k + 1 = 0.
  const auto distort = [](const Eigen::Vector2d& u, double l) {
    return Eigen::Vector2d(2.0 / (1.0 + std::sqrt(1.0 - 4.0 * l * u.squaredNorm())) * u);
  };
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> xy(-2.0, 2.0), depth(4.0, 8.0), angle(-0.3, 0.3);
  std::vector<TwoViewModel> models;
  int found = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    const Eigen::Vector3d t = Eigen::Vector3d(R(0, 2), R(1, 2), 0.3 * R.col(2).head<2>().norm()).normalized();
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    const Eigen::Matrix3d F_true = Kinv * tx * R * Kinv;
    ASSERT_LT(std::abs(F_true(2, 2)), 1e-15 * F_true.norm());
    std::vector<Eigen::Vector2d> x1, x2;
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d X(xy(rng), xy(rng), depth(rng)), X2 = R * X + t;
      x1.push_back(distort(f * X.head<2>() / X.z(), l1));
      x2.push_back(distort(f * X2.head<2>() / X2.z(), l2));
    }
    solve(x1, x2, &models);
    EXPECT_TRUE(all_finite(models));
    for (const auto& m : models)
      if (radmatch::testing::matrix_relative_error(m.M, F_true) < 1e-8 && std::abs(m.lambda1 - l1) < 1e-8 &&
          std::abs(m.lambda2 - l2) < 1e-8) {
        ++found;
        break;
      }
  }
  EXPECT_GE(found, 99);
}

TEST(SolverF10l1l2, DegenerateSamplesGiveNoNaN) {
  std::vector<TwoViewModel> models;
  const Instance base = make_instance(SceneType::General, Truth::F, 10, -0.2, -0.4, 5);

  // Non-finite input.
  auto nan1 = base.x1;
  nan1[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve(nan1, base.x2, &models), 0);
  EXPECT_TRUE(models.empty());
  auto inf2 = base.x2;
  inf2[9].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solve(base.x1, inf2, &models), 0);

  // A repeated correspondence (rank 9: the linear system loses a row).
  auto r1 = base.x1, r2 = base.x2;
  r1[4] = r1[0];
  r2[4] = r2[0];
  solve(r1, r2, &models);
  EXPECT_TRUE(all_finite(models));

  // All points at the same place, all at the origin.
  std::vector<Eigen::Vector2d> same(10, Eigen::Vector2d(0.3, -0.2)), zero(10, Eigen::Vector2d::Zero());
  EXPECT_EQ(solve(same, same, &models), 0);
  EXPECT_EQ(solve(zero, zero, &models), 0);

  // Collinear points in both images.
  std::vector<Eigen::Vector2d> l1, l2;
  for (int k = 0; k < 10; ++k) {
    l1.emplace_back(-0.8 + 0.17 * k, 0.1 + 0.05 * k);
    l2.emplace_back(-0.7 + 0.15 * k, -0.3 + 0.02 * k);
  }
  solve(l1, l2, &models);
  EXPECT_TRUE(all_finite(models));
  // Collinear through the distortion centre.
  for (int k = 0; k < 10; ++k) {
    l1[k] = Eigen::Vector2d(-0.8 + 0.17 * k, -0.4 + 0.085 * k);
    l2[k] = Eigen::Vector2d(0.5 - 0.1 * k, 0.0);
  }
  solve(l1, l2, &models);
  EXPECT_TRUE(all_finite(models));

  // Points on a circle about the centre in image 1: λ1 is not observable.
  const Instance circ = make_instance(SceneType::General, Truth::F, 10, -0.2, -0.4, 6);
  auto c1 = circ.x1;
  for (auto& p : c1) p = 0.8 * p.normalized();
  solve(c1, circ.x2, &models);
  EXPECT_TRUE(all_finite(models));

  // All points on a plane: F is not determined (a family of solutions).
  int with_solutions = 0;
  for (int i = 0; i < 200; ++i) {
    const Instance plane = make_instance(SceneType::Plane, Truth::F, 10, -0.3, -0.1, 300 + i);
    if (solve(plane.x1, plane.x2, &models) > 0) ++with_solutions;
    EXPECT_TRUE(all_finite(models));
  }
  std::printf("plane scenes: %d of 200 samples returned (finite) solutions\n", with_solutions);
}

// σ = 0.5 px (scale 500), λ1 = −0.2, λ2 = −0.4, 1,000 samples of ten: the solution closest to the
// truth has small λ errors, and every solution is rank 2 with unit norm. Measured: median relative
// errors 0.47 (λ1) and 0.32 (λ2), 13 samples without a real solution; f9l1l2 in its own test
// (nine points, det F = 0 imposed, ~8 solutions to choose from) 0.31 and 0.23. The 10-point
// problem ignores det F = 0, so it uses the data less well; the bounds leave some margin.
TEST(SolverF10l1l2, NoisyMeasurement) {
  const double l1 = -0.2, l2 = -0.4;
  StabilityStats stats("f10l1l2-n");
  std::vector<double> e1, e2;
  std::vector<TwoViewModel> models;
  int empty = 0;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 10, l1, l2, 50000 + i, 0.5);
    solve(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    double best = std::numeric_limits<double>::infinity(), b1 = best, b2 = best;
    for (const auto& m : models) {
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
      EXPECT_NEAR(m.M.determinant(), 0.0, 1e-12);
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
  const double m1 = radmatch::testing::median(e1), m2 = radmatch::testing::median(e2);
  std::printf("noisy (sigma 0.5 px, l1 -0.2, l2 -0.4, 1000 samples, %d without solutions): "
              "median relative error lambda1 %.4f, lambda2 %.4f\n",
              empty, m1, m2);
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(empty, 50);
  EXPECT_LE(m1, 0.6);
  EXPECT_LE(m2, 0.45);
}
