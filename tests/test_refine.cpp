// LM refinement (refine/refine.h): from a perturbed start back to the truth, rank 2 kept,
// λ held at zero for the pinhole family.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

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

// H with separate λ's refined from the truth perturbed and both λ's at −0.3, Huber loss at 3 px.
constexpr double kHuberPx = 3.0;
TwoViewModel h_separate_start(const Case& c, uint64_t seed) {
  TwoViewModel start = c.truth;
  start.M = perturb(c.truth.M, 1e-3, seed);
  start.lambda1 = start.lambda2 = -0.3;
  return start;
}

// The refinement's weight of correspondence i (h_geometric_weight at the starting model).
double h_weight(const Case& c, uint64_t seed, int i) {
  const TwoViewModel start = h_separate_start(c, seed);
  return radmatch::h_geometric_weight(start.M, start.lambda1, start.lambda2, c.data.x1[i], c.data.s1, c.data.s2);
}

TwoViewModel refine_h_separate(const Case& c, uint64_t seed, RefineSummary* sum) {
  const TwoViewModel start = h_separate_start(c, seed);
  RefineOptions opt;
  opt.kind = ModelKind::H;
  opt.distortion = DistortionMode::Separate;
  opt.loss_scale_px = kHuberPx;
  return refine_model(start, c.data, c.all, opt, sum);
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
    RefineSummary sum;
    const TwoViewModel r = refine_h_separate(c, seed, &sum);
    ASSERT_TRUE(sum.usable);
    worst = std::max({worst, std::abs(r.lambda1 + 0.2), std::abs(r.lambda2 + 0.4)});
  }
  EXPECT_LT(worst, 0.01);  // 300 points at σ = 0.5 px pin λ down to a few thousandths
}

// The Huber loss on each correspondence's four residuals, weighted (h_geometric_weight): the
// final cost is ½ Σ ρ(|w r|²) with ρ(s) = s up to δ², 2δ√s − δ² beyond, and a fifth of the
// points moved 30 px off the plane do not pull λ away.
TEST(Refine, HuberObjectiveResistsGrossOutliers) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Case c = make_case(SceneType::Plane, -0.2, -0.4, 0.5, seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
    for (size_t i = 0; i < c.data.x2.size(); i += 5) {
      const double a = angle(rng);
      c.data.x2[i] += 30.0 / c.data.s2 * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    RefineSummary sum;
    const TwoViewModel r = refine_h_separate(c, seed, &sum);
    ASSERT_TRUE(sum.usable);
    EXPECT_LT(std::max(std::abs(r.lambda1 + 0.2), std::abs(r.lambda2 + 0.4)), 0.01);
    const Eigen::Matrix3d Hinv = r.M.inverse();
    const double d = kHuberPx;
    double expected = 0.0;
    int beyond = 0;
    for (int i : c.all) {
      double res[4];
      ASSERT_TRUE(h_residuals(r.M, Hinv, r.lambda1, r.lambda2, c.data.x1[i], c.data.x2[i], c.data.s1, c.data.s2, res));
      const double w = h_weight(c, seed, i);
      const double sq = w * w * (res[0] * res[0] + res[1] * res[1] + res[2] * res[2] + res[3] * res[3]);
      beyond += sq > d * d;
      expected += 0.5 * (sq <= d * d ? sq : 2.0 * d * std::sqrt(sq) - d * d);
    }
    EXPECT_GT(beyond, 40);  // the moved points are beyond the loss scale
    EXPECT_NEAR(sum.final_cost, expected, 1e-9 * expected);
  }
}

// The result is the minimum of that per-correspondence weighted Huber objective, with a fifth
// of the points beyond the loss scale: no change of λ1 or λ2 alone lowers it.
TEST(Refine, HuberResultIsTheObjectivesMinimumInLambda) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Case c = make_case(SceneType::Plane, -0.2, -0.4, 0.5, seed);
    std::mt19937_64 rng(seed + 10);
    std::uniform_real_distribution<double> offset(-6.0, 6.0);
    for (size_t i = 0; i < c.data.x2.size(); i += 5) c.data.x2[i] += Eigen::Vector2d(offset(rng), offset(rng)) / c.data.s2;
    RefineSummary sum;
    const TwoViewModel r = refine_h_separate(c, seed, &sum);
    ASSERT_TRUE(sum.usable);
    auto huber_cost = [&](double l1, double l2) {
      const Eigen::Matrix3d Hinv = r.M.inverse();
      double cost = 0.0;
      for (int i : c.all) {
        double res[4];
        if (!h_residuals(r.M, Hinv, l1, l2, c.data.x1[i], c.data.x2[i], c.data.s1, c.data.s2, res)) return HUGE_VAL;
        const double w = h_weight(c, seed, i);
        const double sq = w * w * (res[0] * res[0] + res[1] * res[1] + res[2] * res[2] + res[3] * res[3]);
        cost += 0.5 * (sq <= kHuberPx * kHuberPx ? sq : 2.0 * kHuberPx * std::sqrt(sq) - kHuberPx * kHuberPx);
      }
      return cost;
    };
    const double at = huber_cost(r.lambda1, r.lambda2);
    EXPECT_NEAR(at, sum.final_cost, 1e-9 * at);
    for (const double step : {-1e-3, -1e-4, 1e-4, 1e-3}) {
      EXPECT_GE(huber_cost(r.lambda1 + step, r.lambda2), at * (1.0 - 1e-9)) << seed << " " << step;
      EXPECT_GE(huber_cost(r.lambda1, r.lambda2 + step), at * (1.0 - 1e-9)) << seed << " " << step;
    }
  }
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

// The reported σ of λ is the spread of λ over the noise: one scene, the pixel noise drawn
// again 40 times, each refined from the truth. Counting four degrees of freedom per
// correspondence (all four residuals) made σ half the spread for F and 1/√2 of it for H.
TEST(Refine, LambdaSigmaIsTheSpreadOverNoiseDraws) {
  struct Kind {
    SceneType scene;
    ModelKind model;
  };
  for (const Kind k : {Kind{SceneType::General, ModelKind::F}, Kind{SceneType::Plane, ModelKind::H}}) {
    const Case c = make_case(k.scene, -0.3, -0.3, 0.0, 7);
    RefineOptions o;
    o.kind = k.model;
    o.distortion = DistortionMode::Shared;
    o.loss_scale_px = 0.0;
    o.lambda_sigma = true;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.5);  // pixels
    std::vector<double> lambdas, sigmas;
    for (int draw = 0; draw < 40; ++draw) {
      Case n = c;
      for (auto& x : n.data.x1) x += Eigen::Vector2d(noise(rng), noise(rng)) / n.data.s1;
      for (auto& x : n.data.x2) x += Eigen::Vector2d(noise(rng), noise(rng)) / n.data.s2;
      RefineSummary sum;
      const TwoViewModel m = refine_model(c.truth, n.data, n.all, o, &sum);
      ASSERT_TRUE(sum.usable);
      lambdas.push_back(m.lambda1);
      ASSERT_TRUE(sum.lambda_sigma.has_value());
      sigmas.push_back((*sum.lambda_sigma)[0]);
    }
    const double mean = std::accumulate(lambdas.begin(), lambdas.end(), 0.0) / lambdas.size();
    double ss = 0;
    for (double l : lambdas) ss += (l - mean) * (l - mean);
    const double spread = std::sqrt(ss / (lambdas.size() - 1));
    const double sigma = std::accumulate(sigmas.begin(), sigmas.end(), 0.0) / sigmas.size();
    // 40 draws estimate the spread to about ±11 % (one standard deviation).
    EXPECT_GT(sigma, 0.75 * spread) << model_kind_name(k.model) << ": sigma " << sigma << ", spread " << spread;
    EXPECT_LT(sigma, 1.3 * spread) << model_kind_name(k.model) << ": sigma " << sigma << ", spread " << spread;
  }
}

// RefineSummary::lambda_influence is the leave-one-out move of λ: refitting without a
// correspondence moves λ by what was predicted for it, for F and H, shared and separate λ's,
// on noisy scenes where a tenth of the second points are shifted by up to 1.5 px (inside the
// Huber zone: the moves are large there, and the problem is then least squares).
TEST(Refine, LambdaInfluenceIsTheLeaveOneOutMove) {
  struct Kind {
    SceneType scene;
    ModelKind model;
    DistortionMode mode;
    double l1, l2;
  };
  for (const Kind k : {Kind{SceneType::General, ModelKind::F, DistortionMode::Separate, -0.2, -0.4},
                       Kind{SceneType::General, ModelKind::F, DistortionMode::Shared, -0.3, -0.3},
                       Kind{SceneType::Plane, ModelKind::H, DistortionMode::Separate, -0.2, -0.4}}) {
    Case c = make_case(k.scene, k.l1, k.l2, 0.5, 5);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> offset(-1.5, 1.5);
    for (size_t i = 0; i < c.data.x2.size(); i += 10) c.data.x2[i] += Eigen::Vector2d(offset(rng), offset(rng)) / c.data.s2;
    RefineOptions o;
    o.kind = k.model;
    o.distortion = k.mode;
    o.loss_scale_px = 3.0;
    o.max_iterations = 200;
    const TwoViewModel fit = refine_model(c.truth, c.data, c.all, o);
    RefineOptions io = o;
    io.max_iterations = 0;
    io.lambda_sigma = io.lambda_influence = true;
    RefineSummary s;
    refine_model(fit, c.data, c.all, io, &s);
    ASSERT_EQ(s.lambda_influence.size(), c.all.size());
    // The five largest predicted moves, and every 37th correspondence.
    std::vector<int> order(c.all.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return s.lambda_influence[a].cwiseAbs().maxCoeff() > s.lambda_influence[b].cwiseAbs().maxCoeff(); });
    std::vector<int> checked(order.begin(), order.begin() + 5);
    for (size_t q = 0; q < c.all.size(); q += 37) checked.push_back(static_cast<int>(q));
    const double largest = s.lambda_influence[order[0]].cwiseAbs().maxCoeff();
    EXPECT_GT(largest, 0.3 * s.lambda_sigma->maxCoeff()) << model_kind_name(k.model);  // a test with moves to see
    for (int q : checked) {
      std::vector<int> without = c.all;
      without.erase(without.begin() + q);
      const TwoViewModel m = refine_model(fit, c.data, without, o);
      const Eigen::Vector2d moved(m.lambda1 - fit.lambda1, m.lambda2 - fit.lambda2);
      EXPECT_NEAR(moved.x(), s.lambda_influence[q].x(), 0.1 * std::abs(s.lambda_influence[q].x()) + 0.02 * largest)
          << model_kind_name(k.model) << " " << distortion_mode_name(k.mode) << " correspondence " << q;
      EXPECT_NEAR(moved.y(), s.lambda_influence[q].y(), 0.1 * std::abs(s.lambda_influence[q].y()) + 0.02 * largest)
          << model_kind_name(k.model) << " " << distortion_mode_name(k.mode) << " correspondence " << q;
    }
  }
}
