// H5λ (H and one shared λ from 5 points, Fitzgibbon's Algorithm 2): stability on plane and
// rotation scenes with λ1 = λ2 uniform in [−0.7, 0], the pinhole limit, degenerate samples, and
// the printed noise measurement (σ = 0.5 px, λ = −0.3).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "camera/division_model.h"
#include "solvers/h5l.h"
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
    const double lambda = -0.7 * uniform01(rng);
    const Instance inst = make_instance(scene, Truth::H, 5, lambda, lambda, seed0 + i);
    radmatch::h5l(inst.x1, inst.x2, &models);
    stats.add(models, inst);
    max_solutions = std::max(max_solutions, int(models.size()));
    for (const auto& m : models) {
      ASSERT_EQ(m.lambda1, m.lambda2);
      ASSERT_LE(std::abs(m.lambda1), 10.0);
    }
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  std::printf("%s: at most %d solutions\n", name, max_solutions);
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(max_solutions, 9);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.median_log10_matrix_error(), -10.0);
  EXPECT_LE(stats.failure_rate(), 0.01);
}

}  // namespace

TEST(SolverH5l, StablePlane) { run_stability(SceneType::Plane, "h5l-plane", 5000, 1000000); }
TEST(SolverH5l, StableRotation) { run_stability(SceneType::Rotation, "h5l-rot", 5000, 2000000); }

TEST(SolverH5l, SolutionsSatisfyTheModel) {
  std::vector<TwoViewModel> models;
  for (int i = 0; i < 200; ++i) {
    const double lambda = -0.0025 * i;  // from λ = 0, the pinhole case, to −0.4975
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 5, lambda, lambda, 7000 + i);
    radmatch::h5l(inst.x1, inst.x2, &models);
    bool found = false;
    for (const auto& m : models) {
      if (std::abs(m.lambda1 - lambda) > 1e-8) continue;
      found = true;
      for (int k = 0; k < 5; ++k) {
        const Eigen::Vector3d p1 = radmatch::lift(inst.x1[k], m.lambda1), p2 = radmatch::lift(inst.x2[k], m.lambda2);
        EXPECT_LT(p2.normalized().cross((m.M * p1).normalized()).norm(), 1e-8);
      }
    }
    EXPECT_TRUE(found) << "lambda " << lambda;
  }
}

TEST(SolverH5l, DegenerateSamples) {
  std::vector<TwoViewModel> models;
  const Instance inst = make_instance(SceneType::Plane, Truth::H, 5, -0.3, -0.3, 42);
  ASSERT_GE(radmatch::h5l(inst.x1, inst.x2, &models), 1);
  {  // a repeated correspondence
    auto a = inst.x1, b = inst.x2;
    a[4] = a[1];
    b[4] = b[1];
    EXPECT_EQ(radmatch::h5l(a, b, &models), 0);
  }
  {  // three collinear points in each image
    auto a = inst.x1, b = inst.x2;
    a[2] = 0.4 * a[0] + 0.6 * a[1];
    b[2] = 0.4 * b[0] + 0.6 * b[1];
    radmatch::h5l(a, b, &models);
    EXPECT_TRUE(all_finite(models));
  }
  {  // all points collinear, through the centre and not
    for (double off : {0.0, 0.2}) {
      auto a = inst.x1, b = inst.x2;
      for (int k = 0; k < 5; ++k) {
        a[k] = Eigen::Vector2d(-0.8 + 0.35 * k, off + 0.1 * (-0.8 + 0.35 * k));
        b[k] = Eigen::Vector2d(0.5 * off - 0.7 + 0.3 * k, -0.2 * (-0.7 + 0.3 * k));
      }
      radmatch::h5l(a, b, &models);
      EXPECT_TRUE(all_finite(models));
    }
  }
  {  // all points at the centre; one point everywhere; too few points
    std::vector<Eigen::Vector2d> z(5, Eigen::Vector2d::Zero());
    EXPECT_EQ(radmatch::h5l(z, z, &models), 0);
    std::vector<Eigen::Vector2d> a(5, inst.x1[0]), b(5, inst.x2[0]);
    EXPECT_EQ(radmatch::h5l(a, b, &models), 0);
    std::vector<Eigen::Vector2d> c(inst.x1.begin(), inst.x1.begin() + 4), d(inst.x2.begin(), inst.x2.begin() + 4);
    EXPECT_EQ(radmatch::h5l(c, d, &models), 0);
    EXPECT_TRUE(models.empty());
  }
  {  // random points with no model behind them
    std::mt19937_64 rng(5);
    for (int t = 0; t < 1000; ++t) {
      std::vector<Eigen::Vector2d> a(5), b(5);
      for (int k = 0; k < 5; ++k) {
        a[k] = Eigen::Vector2d(2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0);
        b[k] = Eigen::Vector2d(2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0);
      }
      radmatch::h5l(a, b, &models);
      EXPECT_TRUE(all_finite(models));
    }
  }
}

TEST(SolverH5l, NoisyMeasurement) {
  std::vector<double> errors;
  std::vector<TwoViewModel> models;
  int none = 0;
  for (int i = 0; i < 1000; ++i) {
    const Instance inst = make_instance(i % 2 ? SceneType::Plane : SceneType::Rotation, Truth::H, 5, -0.3, -0.3,
                                        3000000 + i, /*noise_px=*/0.5);
    radmatch::h5l(inst.x1, inst.x2, &models);
    double best = INFINITY;
    for (const auto& m : models) best = std::min(best, lambda_relative_error(m.lambda1, inst.lambda1));
    if (models.empty()) ++none;
    errors.push_back(best);
  }
  std::printf("h5l noisy (sigma = 0.5 px, lambda = -0.3, plane and rotation): median relative lambda error %.3e "
              "over 1000 (%d without a solution)\n",
              median(errors), none);
}
