// LM refinement (refine/refine.h): from a perturbed start back to the truth, rank 2 kept,
// λ held at zero for the pinhole family.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numeric>

#include "data-synth/synth.h"
#include "refine/refine.h"
#include "geometry/pixel_error.h"
#include "support/stability.h"

using namespace radmatch;
using radmatch::synth::SceneType;

namespace {

struct Case {
  TwoViewData data;
  TwoViewModel truth;
  std::vector<int> all;
};

Case make_case(SceneType type, double l1, double l2, double noise, uint64_t seed) {
  synth::SceneParams p;
  p.scene = type;
  p.lambda1 = l1;
  p.lambda2 = l2;
  p.noise_px = noise;
  p.n = 300;
  p.seed = seed;
  const auto s = synth::generate(p);
  Case c;
  c.data.s1 = s.truth.cam1.scale;
  c.data.s2 = s.truth.cam2.scale;
  for (const auto& m : s.matches) {
    c.data.x1.push_back(s.truth.cam1.normalize(m.x1));
    c.data.x2.push_back(s.truth.cam2.normalize(m.x2));
  }
  c.truth.M = type == SceneType::General ? *s.truth.F : *s.truth.H;
  c.truth.lambda1 = l1;
  c.truth.lambda2 = l2;
  c.all.resize(c.data.x1.size());
  std::iota(c.all.begin(), c.all.end(), 0);
  return c;
}

Eigen::Matrix3d perturb(const Eigen::Matrix3d& M, double amount, uint64_t seed) {
  srand(static_cast<unsigned>(seed));
  return M + amount * M.norm() * Eigen::Matrix3d::Random();
}

}  // namespace

TEST(Refine, FundamentalWithSeparateDistortionConverges) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Case c = make_case(SceneType::General, -0.2, -0.4, 0.0, seed);
    TwoViewModel start = c.truth;
    // A rank-2 start away from the truth.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(perturb(c.truth.M, 1e-3, seed), Eigen::ComputeFullU | Eigen::ComputeFullV);
    start.M = svd.matrixU() * Eigen::Vector3d(svd.singularValues()(0), svd.singularValues()(1), 0).asDiagonal() *
              svd.matrixV().transpose();
    start.lambda1 = -0.1;
    start.lambda2 = -0.5;
    RefineOptions opt;
    opt.kind = ModelKind::F;
    opt.distortion = DistortionMode::Separate;
    opt.loss_scale_px = 0;  // noise-free: plain least squares
    opt.max_iterations = 200;
    RefineSummary sum;
    const TwoViewModel r = refine_model(start, c.data, c.all, opt, &sum);
    ASSERT_TRUE(sum.usable);
    EXPECT_LT(sum.final_cost, 1e-10 * sum.initial_cost);
    EXPECT_NEAR(r.lambda1, -0.2, 1e-6);
    EXPECT_NEAR(r.lambda2, -0.4, 1e-6);
    EXPECT_LT(radmatch::testing::matrix_relative_error(r.M, c.truth.M), 1e-6);
    EXPECT_NEAR(r.M.norm(), 1.0, 1e-12);
    EXPECT_LT(std::abs(Eigen::JacobiSVD<Eigen::Matrix3d>(r.M).singularValues()(2)), 1e-12);
  }
}

TEST(Refine, HomographyWithSeparateDistortionConvergesUnderNoise) {
  double worst = 0.0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Case c = make_case(SceneType::Plane, -0.2, -0.4, 0.5, seed);
    TwoViewModel start = c.truth;
    start.M = perturb(c.truth.M, 1e-3, seed);
    start.lambda1 = start.lambda2 = -0.3;
    RefineOptions opt;
    opt.kind = ModelKind::H;
    opt.distortion = DistortionMode::Separate;
    opt.loss_scale_px = 3.0;
    RefineSummary sum;
    const TwoViewModel r = refine_model(start, c.data, c.all, opt, &sum);
    ASSERT_TRUE(sum.usable);
    worst = std::max({worst, std::abs(r.lambda1 + 0.2), std::abs(r.lambda2 + 0.4)});
  }
  EXPECT_LT(worst, 0.01);  // 300 points at σ = 0.5 px pin λ down to a few thousandths
}

TEST(Refine, SharedTiesAndNoneHoldsLambda) {
  Case c = make_case(SceneType::General, -0.3, -0.3, 0.3, 9);
  TwoViewModel start = c.truth;
  start.lambda1 = start.lambda2 = -0.25;
  RefineOptions opt;
  opt.kind = ModelKind::F;
  opt.distortion = DistortionMode::Shared;
  const TwoViewModel shared = refine_model(start, c.data, c.all, opt);
  EXPECT_EQ(shared.lambda1, shared.lambda2);
  EXPECT_NEAR(shared.lambda1, -0.3, 0.01);
  opt.distortion = DistortionMode::None;
  const TwoViewModel none = refine_model(start, c.data, c.all, opt);
  EXPECT_EQ(none.lambda1, 0.0);
  EXPECT_EQ(none.lambda2, 0.0);
}
