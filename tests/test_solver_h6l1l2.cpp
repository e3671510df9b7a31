// H6λ1λ2 (H, λ1, λ2 from 6 points, Kukelova et al. 2015 §4): stability on plane and rotation
// scenes with λ1, λ2 independent and uniform in [−0.7, 0], the derivation checked step by step,
// degenerate samples, and the printed noise measurement (σ = 0.5 px, λ1 = −0.2, λ2 = −0.4).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "camera/division_model.h"
#include "solvers/h6l1l2.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

void run_stability(SceneType scene, const char* name, int n_instances, uint64_t seed0) {
  StabilityStats stats(name);
  std::vector<TwoViewModel> models;
  std::mt19937_64 rng(seed0);
  int max_solutions = 0;
  for (int i = 0; i < n_instances; ++i) {
    const double l1 = -0.7 * uniform01(rng), l2 = -0.7 * uniform01(rng);
    const Instance inst = make_instance(scene, Truth::H, 6, l1, l2, seed0 + i);
    radmatch::h6l1l2(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    max_solutions = std::max(max_solutions, int(models.size()));
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(max_solutions, 2);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

}  // namespace

TEST(SolverH6l1l2, StablePlane) { run_stability(SceneType::Plane, "h6l1l2-pl", 10000, 1000000); }
TEST(SolverH6l1l2, StableRotation) { run_stability(SceneType::Rotation, "h6l1l2-rot", 10000, 2000000); }

// The paper's steps on the true model: eq. (5) holds for v1 built from the truth (and w' does
// not enter it), the truth satisfies v7 = λ1 v3, v8 = λ1 v6, and both rows (a), (b) of step 3.
TEST(SolverH6l1l2, DerivationHoldsOnTruth) {
  for (int i = 0; i < 100; ++i) {
    const double l1 = -0.1 - 0.005 * i, l2 = -0.6 + 0.004 * i;
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 6, l1, l2, 500 + i);
    const Eigen::Matrix3d& H = inst.M;
    Eigen::Matrix<double, 8, 1> v1;
    v1 << H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2), l1 * H(0, 2), l1 * H(1, 2);
    for (int k = 0; k < 6; ++k) {
      const double x = inst.x1[k].x(), y = inst.x1[k].y(), xp = inst.x2[k].x(), yp = inst.x2[k].y();
      const double r2 = x * x + y * y, rp2 = xp * xp + yp * yp;
      Eigen::Matrix<double, 8, 1> row;
      row << -yp * x, -yp * y, -yp, xp * x, xp * y, xp, -yp * r2, xp * r2;
      EXPECT_NEAR(row.dot(v1), 0.0, 1e-12);
      const Eigen::Vector3d p1 = radmatch::lift(inst.x1[k], l1);
      const double wp = 1.0 + l2 * rp2;
      EXPECT_NEAR(yp * H.row(2).dot(p1) - wp * H.row(1).dot(p1), 0.0, 1e-12);
      EXPECT_NEAR(wp * H.row(0).dot(p1) - xp * H.row(2).dot(p1), 0.0, 1e-12);
    }
  }
}

TEST(SolverH6l1l2, SolutionsSatisfyTheModel) {
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 200; ++i) {
    const double l1 = -0.6 + 0.003 * i, l2 = -0.003 * i;  // includes the pinhole case λ2 = 0
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 6, l1, l2, 7000 + i);
    radmatch::h6l1l2(inst.x1, inst.x2, &models);
    bool found = false;
    for (const auto& m : models) {
      if (std::abs(m.lambda1 - l1) > 1e-8 || std::abs(m.lambda2 - l2) > 1e-8) continue;
      found = true;
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d p1 = radmatch::lift(inst.x1[k], m.lambda1), p2 = radmatch::lift(inst.x2[k], m.lambda2);
        EXPECT_LT(p2.normalized().cross((m.M * p1).normalized()).norm(), 1e-8);
      }
    }
    EXPECT_TRUE(found) << "lambda " << l1 << ", " << l2;
  }
}

TEST(SolverH6l1l2, DegenerateSamples) {
  std::vector<TwoViewModel> models;
  const Instance inst = make_instance(SceneType::Plane, Truth::H, 6, -0.2, -0.4, 42);
  ASSERT_GE(radmatch::h6l1l2(inst.x1, inst.x2, &models), 1);
  {  // a repeated correspondence
    auto a = inst.x1, b = inst.x2;
    a[5] = a[1];
    b[5] = b[1];
    EXPECT_EQ(radmatch::h6l1l2(a, b, &models), 0);
  }
  {  // three collinear points in each image
    auto a = inst.x1, b = inst.x2;
    a[2] = 0.4 * a[0] + 0.6 * a[1];
    b[2] = 0.4 * b[0] + 0.6 * b[1];
    radmatch::h6l1l2(a, b, &models);
    EXPECT_TRUE(all_finite(models));
  }
  {  // all points collinear, through the centre and not
    for (double off : {0.0, 0.2}) {
      std::vector<Eigen::Vector2d> a(6), b(6);
      for (int k = 0; k < 6; ++k) {
        a[k] = Eigen::Vector2d(-0.8 + 0.3 * k, off + 0.1 * (-0.8 + 0.3 * k));
        b[k] = Eigen::Vector2d(0.5 * off - 0.7 + 0.25 * k, -0.2 * (-0.7 + 0.25 * k));
      }
      radmatch::h6l1l2(a, b, &models);
      EXPECT_TRUE(all_finite(models));
    }
  }
  {  // the image-1 points all at the centre; one point everywhere; too few points
    std::vector<Eigen::Vector2d> z(6, Eigen::Vector2d::Zero());
    EXPECT_EQ(radmatch::h6l1l2(z, inst.x2, &models), 0);
    std::vector<Eigen::Vector2d> a(6, inst.x1[0]), b(6, inst.x2[0]);
    EXPECT_EQ(radmatch::h6l1l2(a, b, &models), 0);
    std::vector<Eigen::Vector2d> c(inst.x1.begin(), inst.x1.begin() + 5), d(inst.x2.begin(), inst.x2.begin() + 5);
    EXPECT_EQ(radmatch::h6l1l2(c, d, &models), 0);
    EXPECT_TRUE(models.empty());
  }
  {  // random points with no model behind them
    std::mt19937_64 rng(5);
    for (int t = 0; t < 1000; ++t) {
      std::vector<Eigen::Vector2d> a(6), b(6);
      for (int k = 0; k < 6; ++k) {
        a[k] = Eigen::Vector2d(2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0);
        b[k] = Eigen::Vector2d(2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0);
      }
      radmatch::h6l1l2(a, b, &models);
      EXPECT_TRUE(all_finite(models));
    }
  }
}

TEST(SolverH6l1l2, NoisyMeasurement) {
  std::vector<double> e1, e2;
  std::vector<TwoViewModel> models;
  int none = 0;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 6, -0.2, -0.4,
                                        3000000 + i, /*noise_px=*/0.5);
    radmatch::h6l1l2(inst.x1, inst.x2, &models);
    double best = INFINITY, b1 = INFINITY, b2 = INFINITY;
    for (const auto& m : models) {
      const double a1 = lambda_relative_error(m.lambda1, inst.lambda1), a2 = lambda_relative_error(m.lambda2, inst.lambda2);
      if (std::max(a1, a2) < best) {
        best = std::max(a1, a2);
        b1 = a1;
        b2 = a2;
      }
    }
    if (models.empty()) ++none;
    e1.push_back(b1);
    e2.push_back(b2);
  }
  std::printf("h6l1l2 noisy (sigma = 0.5 px, lambda1 = -0.2, lambda2 = -0.4, plane and rotation): median relative "
              "error lambda1 %.3e, lambda2 %.3e over 1000 (%d without a solution)\n",
              median(e1), median(e2), none);
}
