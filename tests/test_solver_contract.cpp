// The contract every registered minimal solver keeps (PoseLib style: the sample in, every real
// solution out, the count returned), checked for each entry of the registry:
//   * on noise-free data-synth samples of its kind it finds the true model;
//   * every model is finite with unit Frobenius norm, and the count is the vector's size;
//   * degenerate samples (repeated, collinear, NaN/Inf, all at one point) give no or finite models;
//   * fewer points than its sample size give no model (and an empty vector).
// Per-solver tests keep what is specific: stability statistics, the solver's own equations.
// The sampled-λ generators are held to the same contract with λ on their grid.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "solvers/registry.h"
#include "solvers/sampled_lambda.h"
#include "support/stability.h"

using radmatch::DistortionMode;
using radmatch::ModelKind;
using radmatch::SolverInfo;
using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

// The sample of an instance: the solver's sample size, λ as its distortion mode allows.
Instance instance_for(const SolverInfo& s, uint64_t seed, double lambda1 = -0.3, double lambda2 = -0.15) {
  const double l1 = s.distortion == DistortionMode::None ? 0.0 : lambda1;
  const double l2 = s.distortion == DistortionMode::None ? 0.0 : s.distortion == DistortionMode::Shared ? l1 : lambda2;
  const bool f = s.kind == ModelKind::F;
  return make_instance(f ? SceneType::General : SceneType::Plane, f ? Truth::F : Truth::H, s.sample_size, l1, l2,
                       seed);
}

// Solves and checks what holds for every call: count = size, finite models with unit norm.
int solve_checked(const SolverInfo& s, std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                  std::vector<TwoViewModel>* models) {
  const int n = s.solve(x1, x2, models);
  EXPECT_EQ(n, static_cast<int>(models->size())) << s.name;
  EXPECT_TRUE(all_finite(*models)) << s.name;
  for (const auto& m : *models) EXPECT_NEAR(m.M.norm(), 1.0, 1e-12) << s.name;
  return n;
}

// The smallest max(matrix error, λ errors) of the solutions against the truth.
double best_error(const std::vector<TwoViewModel>& models, const Instance& truth) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& m : models)
    best = std::min(best, std::max({matrix_relative_error(m.M, truth.M), lambda_relative_error(m.lambda1, truth.lambda1),
                                    lambda_relative_error(m.lambda2, truth.lambda2)}));
  return best;
}

class SolverContract : public ::testing::TestWithParam<SolverInfo> {};

TEST_P(SolverContract, FindsTheTruthOnNoiseFreeSamples) {
  const SolverInfo& s = GetParam();
  std::vector<TwoViewModel> models;
  constexpr int kInstances = 200;
  int found = 0;
  for (int k = 0; k < kInstances; ++k) {
    // A sampled-λ generator finds the truth where λ is on its grid (solvers/sampled_lambda.h).
    const double l1 = s.sampled_lambda ? radmatch::kSampledLambdas[k % 3] : -0.6 + 0.003 * k;
    const double l2 = s.sampled_lambda ? radmatch::kSampledLambdas[(k / 3) % 3] : -0.002 * k;
    const Instance inst = instance_for(s, 5000 + k, l1, l2);
    solve_checked(s, inst.x1, inst.x2, &models);
    if (best_error(models, inst) <= 1e-6) ++found;
  }
  std::printf("%s: the truth within 1e-6 in %d of %d noise-free samples\n", s.name, found, kInstances);
  // The stability tests measure the rare failures (≤ 2 % for every solver); a solver that finds
  // the truth in fewer than 95 % of the samples breaks its contract.
  EXPECT_GE(found, kInstances * 95 / 100) << s.name;
}

TEST_P(SolverContract, DegenerateSamplesGiveNoOrFiniteModels) {
  const SolverInfo& s = GetParam();
  const int n = s.sample_size;
  std::vector<TwoViewModel> models;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Instance inst = instance_for(s, seed);
    // One point repeated.
    auto x1 = inst.x1, x2 = inst.x2;
    x1[n - 1] = x1[0];
    x2[n - 1] = x2[0];
    solve_checked(s, x1, x2, &models);
    // All points the same, all at the origin.
    std::vector<Eigen::Vector2d> same1(n, inst.x1[0]), same2(n, inst.x2[0]), zeros(n, Eigen::Vector2d::Zero());
    solve_checked(s, same1, same2, &models);
    solve_checked(s, zeros, zeros, &models);
    // Collinear in both images, and in image 1 only.
    for (int i = 0; i < n; ++i) {
      const double t = -0.8 + 1.6 * i / (n - 1);
      x1[i] = Eigen::Vector2d(t, 0.3 * t + 0.1);
      x2[i] = Eigen::Vector2d(0.9 * t - 0.05, -0.4 * t + 0.2);
    }
    solve_checked(s, x1, x2, &models);
    solve_checked(s, x1, inst.x2, &models);
    // Non-finite coordinates.
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      x1 = inst.x1;
      x2 = inst.x2;
      x2[n - 1].y() = bad;
      solve_checked(s, x1, x2, &models);
      x1[0].x() = -bad;
      solve_checked(s, x1, inst.x2, &models);
    }
  }
}

TEST_P(SolverContract, TooFewPointsGiveNoModel) {
  const SolverInfo& s = GetParam();
  const Instance inst = instance_for(s, 7);
  const size_t short_n = static_cast<size_t>(s.sample_size - 1);
  std::vector<TwoViewModel> models(3);
  EXPECT_EQ(s.solve(std::span(inst.x1).first(short_n), std::span(inst.x2).first(short_n), &models), 0) << s.name;
  EXPECT_TRUE(models.empty()) << s.name;
  models.resize(3);
  EXPECT_EQ(s.solve(std::span(inst.x1), std::span(inst.x2).first(short_n), &models), 0) << s.name;
  EXPECT_TRUE(models.empty()) << s.name;
  models.resize(3);
  EXPECT_EQ(s.solve(std::span(inst.x1).first(short_n), std::span(inst.x2), &models), 0) << s.name;
  EXPECT_TRUE(models.empty()) << s.name;
  EXPECT_EQ(s.solve({}, {}, &models), 0) << s.name;
}

std::string solver_name(const ::testing::TestParamInfo<SolverInfo>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Registry, SolverContract, ::testing::ValuesIn(radmatch::all_solvers().begin(),
                                                                        radmatch::all_solvers().end()),
                         solver_name);

}  // namespace
