// F7 (pinhole fundamental matrix from 7 points): stability on general scenes with λ = 0,
// degenerate samples, the cubic solver, and a printed noise measurement.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "solvers/f7.h"
#include "solvers/algebra/polynomial.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

TEST(SolverF7, StableGeneral) {
  StabilityStats stats("f7", /*check_lambda=*/false);
  std::vector<TwoViewModel> models;
  int max_solutions = 0;
  double max_det = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 7, 0.0, 0.0, 1000000 + i);
    radmatch::f7(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    max_solutions = std::max(max_solutions, int(models.size()));
    for (const auto& m : models) max_det = std::max(max_det, std::abs(m.M.determinant()));
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  std::printf("f7: at most %d solutions, max |det F| = %.1e\n", max_solutions, max_det);
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(max_solutions, 3);
  EXPECT_LT(max_det, 1e-10);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

TEST(SolverF7, SolutionsSatisfyTheConstraints) {
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 200; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 7, 0.0, 0.0, 5000 + i);
    ASSERT_GE(radmatch::f7(inst.x1, inst.x2, &models), 1);
    for (const auto& m : models) {
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
      for (int k = 0; k < 7; ++k)
        EXPECT_LT(std::abs(inst.x2[k].homogeneous().dot(m.M * inst.x1[k].homogeneous())), 1e-12);
    }
  }
}

TEST(SolverF7, DegenerateSamples) {
  std::vector<TwoViewModel> models;
  // All points on a plane: the constraints have rank 6, so no unique pencil.
  for (int i = 0; i < 200; ++i) {
    const Instance inst = make_instance(SceneType::Plane, Truth::F, 7, 0.0, 0.0, 9000 + i);
    radmatch::f7(inst.x1, inst.x2, &models);
    EXPECT_TRUE(all_finite(models));
  }
  const Instance inst = make_instance(SceneType::General, Truth::F, 7, 0.0, 0.0, 77);
  // A repeated correspondence.
  {
    auto a = inst.x1, b = inst.x2;
    a[6] = a[2];
    b[6] = b[2];
    EXPECT_EQ(radmatch::f7(a, b, &models), 0);
  }
  // All points collinear in each image.
  {
    auto a = inst.x1, b = inst.x2;
    for (int k = 2; k < 7; ++k) {
      a[k] = a[0] + 0.3 * k * (a[1] - a[0]);
      b[k] = b[0] + (0.2 * k - 0.1) * (b[1] - b[0]);
    }
    radmatch::f7(a, b, &models);
    EXPECT_TRUE(all_finite(models));
  }
  // Everything at one point; too few points.
  {
    std::vector<Eigen::Vector2d> a(7, inst.x1[0]), b(7, inst.x2[0]);
    EXPECT_EQ(radmatch::f7(a, b, &models), 0);
    std::vector<Eigen::Vector2d> c(inst.x1.begin(), inst.x1.begin() + 6), d(inst.x2.begin(), inst.x2.begin() + 6);
    EXPECT_EQ(radmatch::f7(c, d, &models), 0);
    EXPECT_TRUE(models.empty());
  }
}

TEST(Polynomial, CubicRoots) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int t = 0; t < 10000; ++t) {
    double r[3] = {u(rng), u(rng), u(rng)};
    const double s = u(rng) + 4.0;  // leading coefficient in [1, 7]
    // s (x − r0)(x − r1)(x − r2)
    const double c2 = -s * (r[0] + r[1] + r[2]), c1 = s * (r[0] * r[1] + r[0] * r[2] + r[1] * r[2]),
                 c0 = -s * r[0] * r[1] * r[2];
    double got[3];
    const int n = radmatch::poly::solve_cubic(s, c2, c1, c0, got);
    for (int j = 0; j < 3; ++j) {
      double best = INFINITY;
      for (int k = 0; k < n; ++k) best = std::min(best, std::abs(got[k] - r[j]));
      // Close roots are ill-conditioned (error ~ eps / gap): relax the bound near a double root.
      const double gap = std::min(std::abs(r[j] - r[(j + 1) % 3]), std::abs(r[j] - r[(j + 2) % 3]));
      EXPECT_LT(best, gap > 1e-2 ? 1e-9 : 1e-4) << t;
    }
  }
  double one[3];
  EXPECT_EQ(radmatch::poly::solve_cubic(1.0, 0.0, 1.0, 0.0, one), 1);  // x³ + x
  EXPECT_NEAR(one[0], 0.0, 1e-15);
  EXPECT_EQ(radmatch::poly::solve_cubic(0.0, 1.0, -3.0, 2.0, one), 2);  // degenerates to a quadratic
}

TEST(SolverF7, NoisyMeasurement) {
  std::vector<double> errors;
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(SceneType::General, Truth::F, 7, 0.0, 0.0, 3000000 + i, /*noise_px=*/0.5);
    radmatch::f7(inst.x1, inst.x2, &models);
    double best = INFINITY;
    for (const auto& m : models) best = std::min(best, matrix_relative_error(m.M, inst.M));
    errors.push_back(best);
  }
  std::printf("f7 noisy (sigma = 0.5 px, lambda = 0): median relative matrix error %.3e over 1000\n",
              median(errors));
}
