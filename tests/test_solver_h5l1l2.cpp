// H5λ1λ2 (Kukelova et al. 2015): stability on plane and pure-rotation scenes with independent
// λ1, λ2, degenerate samples and a printed noise measurement (issue 3).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "solvers/h5l1l2.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

// Transfer residual of the sample under a model: max |p2 × H p1| on unit vectors.
double max_transfer_residual(const TwoViewModel& m, const Instance& inst) {
  double worst = 0.0;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d p1 = radmatch::lift(inst.x1[i], m.lambda1).normalized();
    const Eigen::Vector3d p2 = radmatch::lift(inst.x2[i], m.lambda2).normalized();
    worst = std::max(worst, p2.cross((m.M * p1).normalized()).norm());
  }
  return worst;
}

StabilityStats run_stability(const char* name, SceneType scene, int instances, uint64_t seed0,
                             bool shared_lambda = false) {
  std::mt19937_64 rng(seed0);
  std::uniform_real_distribution<double> lambda_dist(-0.7, 0.0);
  StabilityStats stats(name);
  std::vector<TwoViewModel> models;
  for (int k = 0; k < instances; ++k) {
    const double l1 = lambda_dist(rng);
    const double l2 = shared_lambda ? l1 : lambda_dist(rng);
    const Instance inst = make_instance(scene, Truth::H, 5, l1, l2, seed0 + k);
    radmatch::h5l1l2(inst.x1, inst.x2, &models);
    stats.add(models, inst);
  }
  return stats;
}

void expect_stable(const StabilityStats& stats) {
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
  EXPECT_LE(stats.mean_solutions(), 5.0);
}

}  // namespace

TEST(H5l1l2, StabilityPlaneScenes) { expect_stable(run_stability("h5l1l2-pl", SceneType::Plane, 10000, 1000)); }

TEST(H5l1l2, StabilityRotationScenes) {
  expect_stable(run_stability("h5l1l2-rot", SceneType::Rotation, 10000, 200000));
}

TEST(H5l1l2, StabilitySharedLambda) {
  expect_stable(run_stability("h5l1l2-eq", SceneType::Plane, 2000, 400000, true));
}

TEST(H5l1l2, SolutionsAreUnitNormAndSatisfyTheSample) {
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    for (SceneType scene : {SceneType::Plane, SceneType::Rotation}) {
      const Instance inst = make_instance(scene, Truth::H, 5, -0.15, -0.45, seed);
      const int n = radmatch::h5l1l2(inst.x1, inst.x2, &models);
      ASSERT_EQ(n, static_cast<int>(models.size()));
      ASSERT_GE(n, 1);
      ASSERT_LE(n, 5);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : models) {
        EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
        const double res = max_transfer_residual(m, inst);
        best = std::min(best, res);
        // Every solution of (20) solves the sample; those with physically plausible λ are
        // well conditioned (spurious ones with |λ| ≫ 1 and a nearly singular H may not be).
        if (std::abs(m.lambda1) <= 1.0 && std::abs(m.lambda2) <= 1.0) {
          EXPECT_LT(res, 1e-7);
        }
      }
      EXPECT_LT(best, 1e-11);
    }
  }
}

TEST(H5l1l2, NoDistortion) {
  // λ1 = λ2 = 0 exactly is an ordinary solution of (20), nothing special.
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const Instance inst = make_instance(SceneType::Plane, Truth::H, 5, 0.0, 0.0, seed);
    radmatch::h5l1l2(inst.x1, inst.x2, &models);
    ASSERT_TRUE(all_finite(models));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : models)
      best = std::min(best, std::max({std::abs(m.lambda1), std::abs(m.lambda2),
                                      matrix_relative_error(m.M, inst.M)}));
    EXPECT_LT(best, 1e-8) << "seed " << seed;
  }
}

// Too few points: tests/test_solver_contract.cpp.

TEST(H5l1l2, DegenerateSamplesGiveNoNaN) {
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    const SceneType scene = seed % 2 ? SceneType::Plane : SceneType::Rotation;
    const Instance inst = make_instance(scene, Truth::H, 5, -0.3, -0.2, seed);
    // One point repeated.
    Instance rep = inst;
    rep.x1[4] = rep.x1[1];
    rep.x2[4] = rep.x2[1];
    radmatch::h5l1l2(rep.x1, rep.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // All five the same point.
    for (int i = 0; i < 5; ++i) rep.x1[i] = inst.x1[0], rep.x2[i] = inst.x2[0];
    EXPECT_EQ(radmatch::h5l1l2(rep.x1, rep.x2, &models), 0);
    // Collinear in both images, and in image 1 only.
    Instance lin = inst;
    for (int i = 0; i < 5; ++i) {
      const double t = -0.8 + 0.4 * i;
      lin.x1[i] = Eigen::Vector2d(t, 0.3 * t + 0.1);
      lin.x2[i] = Eigen::Vector2d(0.9 * t - 0.05, -0.4 * t + 0.2);
    }
    radmatch::h5l1l2(lin.x1, lin.x2, &models);
    EXPECT_TRUE(all_finite(models));
    lin.x2 = inst.x2;
    radmatch::h5l1l2(lin.x1, lin.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // Three points on a line through the centre in image 2 (no radial information there).
    Instance radial = inst;
    for (int i = 0; i < 3; ++i) radial.x2[i] = (0.3 + 0.3 * i) * Eigen::Vector2d(0.6, 0.8);
    radmatch::h5l1l2(radial.x1, radial.x2, &models);
    EXPECT_TRUE(all_finite(models));
    // Points at the distortion centre, and points on the axes.
    Instance centre = inst;
    centre.x2[2].setZero();
    radmatch::h5l1l2(centre.x1, centre.x2, &models);
    EXPECT_TRUE(all_finite(models));
    Instance axes = inst;
    axes.x2[0].x() = 0.0;
    axes.x2[1].y() = 0.0;
    axes.x1[2].x() = 0.0;
    radmatch::h5l1l2(axes.x1, axes.x2, &models);
    EXPECT_TRUE(all_finite(models));
    std::vector<Eigen::Vector2d> zeros(5, Eigen::Vector2d::Zero());
    EXPECT_EQ(radmatch::h5l1l2(zeros, zeros, &models), 0);
  }
  Instance inst = make_instance(SceneType::Plane, Truth::H, 5, -0.3, -0.2, 3);
  inst.x2[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(radmatch::h5l1l2(inst.x1, inst.x2, &models), 0);
  inst.x2[4].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(radmatch::h5l1l2(inst.x1, inst.x2, &models), 0);
}

TEST(H5l1l2, RandomCorrespondencesGiveFiniteModels) {
  // Outlier samples, as RANSAC draws them: any answer, but never NaN or Inf.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<TwoViewModel> models;
  for (int k = 0; k < 20000; ++k) {
    std::vector<Eigen::Vector2d> a(5), b(5);
    for (int i = 0; i < 5; ++i) a[i] = {u(rng), u(rng)}, b[i] = {u(rng), u(rng)};
    const int count = radmatch::h5l1l2(a, b, &models);
    ASSERT_EQ(count, static_cast<int>(models.size()));
    ASSERT_TRUE(all_finite(models)) << "sample " << k;
  }
}

TEST(H5l1l2, NoisyMeasurement) {
  // Not a pass line: σ = 0.5 px, λ1 = −0.2, λ2 = −0.4, the solution closest to the truth.
  for (SceneType scene : {SceneType::Plane, SceneType::Rotation}) {
    std::vector<double> e1, e2;
    std::vector<TwoViewModel> models;
    int empty = 0;
    for (int k = 0; k < 1000; ++k) {
      const Instance inst = make_instance(scene, Truth::H, 5, -0.2, -0.4, 900000 + k, 0.5);
      radmatch::h5l1l2(inst.x1, inst.x2, &models);
      ASSERT_TRUE(all_finite(models));
      if (models.empty()) {
        ++empty;
        continue;
      }
      double best = std::numeric_limits<double>::infinity(), b1 = best, b2 = best;
      for (const auto& m : models) {
        const double d1 = std::abs(m.lambda1 + 0.2), d2 = std::abs(m.lambda2 + 0.4);
        if (std::hypot(d1, d2) < best) best = std::hypot(d1, d2), b1 = d1, b2 = d2;
      }
      e1.push_back(b1);
      e2.push_back(b2);
    }
    std::printf("h5l1l2 noisy %s (sigma 0.5 px, lambda1 -0.2, lambda2 -0.4): median |dlambda1| %.4g "
                "(relative %.4g), median |dlambda2| %.4g (relative %.4g), no solution in %d of 1000\n",
                radmatch::synth::scene_name(scene), median(e1), median(e1) / 0.2, median(e2),
                median(e2) / 0.4, empty);
  }
}
