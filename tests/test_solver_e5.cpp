// E5 (Nistér 2004; Stewénius, Engels, Nistér 2006): stability on random calibrated scenes, the
// cubic constraints on every solution, degenerate samples, the sampled-λ variant on data-synth
// scenes with λ on its grid, and the relative pose read from E.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "solvers/e5.h"
#include "solvers/relative_pose.h"
#include "solvers/sampled_lambda.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// A random calibrated scene: camera 1 at the origin looking down +z, points in the box
// [−1, 1]² × [2, 6]; camera 2 at a random centre (|C| ≤ 2), looking at the box's centre up to a
// random 0.3 rad tilt, with a random roll. Points are drawn until 5 are in front of camera 2
// within 60° of its axis (camera 1's field of view is ±26.6°..±63° by the box). Calibrated
// points x = X_xy / X_z (focal 1).
struct CalibratedScene {
  Eigen::Matrix3d R;  // X2 = R X1 + t
  Eigen::Vector3d t;
  Eigen::Matrix3d E;  // [t]×R, unit norm
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<Eigen::Vector3d> X1;
};

CalibratedScene random_scene(std::mt19937_64& rng, int n = 5) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  CalibratedScene s;
  const Eigen::Vector3d centre(0.0, 0.0, 4.0);
  Eigen::Vector3d C;
  do C = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0;
  while (C.norm() > 2.0 || C.norm() < 0.05);
  // The optical axis of camera 2 (in camera 1's frame), tilted off the direction to the centre.
  Eigen::Vector3d axis = (centre - C).normalized();
  axis = (Eigen::AngleAxisd(0.3 * std::abs(u(rng)), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()) *
          axis).normalized();
  Eigen::Vector3d any = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Vector3d right = axis.cross(any).normalized();
  right = Eigen::AngleAxisd(M_PI * u(rng), axis) * right;
  const Eigen::Vector3d down = axis.cross(right);
  Eigen::Matrix3d R2w;  // rows: camera 2's axes in camera 1's frame
  R2w.row(0) = right;
  R2w.row(1) = down;
  R2w.row(2) = axis;
  s.R = R2w;
  s.t = -R2w * C;
  s.E = skew(s.t) * s.R;
  s.E /= s.E.norm();
  while (static_cast<int>(s.x1.size()) < n) {
    const Eigen::Vector3d X(u(rng), u(rng), 4.0 + 2.0 * u(rng));
    const Eigen::Vector3d X2 = s.R * X + s.t;
    if (!(X2.z() > 0.1) || X2.head<2>().norm() > std::tan(M_PI / 3.0) * X2.z()) continue;
    s.X1.push_back(X);
    s.x1.push_back(X.head<2>() / X.z());
    s.x2.push_back(X2.head<2>() / X2.z());
  }
  return s;
}

double best_error(const std::vector<TwoViewModel>& models, const Eigen::Matrix3d& truth) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& m : models) best = std::min(best, matrix_relative_error(m.M, truth));
  return best;
}

// |det E| and ‖2EEᵀE − tr(EEᵀ)E‖ for ‖E‖ = 1.
double constraint_residual(const Eigen::Matrix3d& E) {
  const Eigen::Matrix3d EEt = E * E.transpose();
  return std::max(std::abs(E.determinant()), (2.0 * EEt * E - EEt.trace() * E).norm());
}

int instances_from_env(int fallback) {
  const char* v = std::getenv("RADMATCH_E5_INSTANCES");
  return v ? std::atoi(v) : fallback;
}

// A data-synth calibrated instance (as tests/test_solver_e6l.cpp): normalised distorted points,
// focal lengths in normalised units, E = [t]×R.
struct SynthInstance {
  Instance inst;
  double f1 = 1.0, f2 = 1.0;
};

SynthInstance make_synth(int n, double lambda, uint64_t seed) {
  radmatch::synth::SceneParams p;
  p.scene = SceneType::General;
  p.lambda1 = p.lambda2 = lambda;
  p.n = n;
  p.seed = seed;
  const radmatch::synth::Scene s = radmatch::synth::generate(p);
  SynthInstance out;
  const Eigen::Matrix3d E = skew(s.truth.t) * s.truth.R;
  out.inst.M = E / E.norm();
  out.inst.lambda1 = out.inst.lambda2 = lambda;
  out.f1 = s.truth.focal1_px / s.truth.cam1.scale;
  out.f2 = s.truth.focal2_px / s.truth.cam2.scale;
  for (const auto& c : s.matches) {
    out.inst.x1.push_back(s.truth.cam1.normalize(c.x1));
    out.inst.x2.push_back(s.truth.cam2.normalize(c.x2));
  }
  return out;
}

}  // namespace

// Noise-free stability: 10,000 random scenes (RADMATCH_E5_INSTANCES overrides). A failure is an
// instance with no solution within 1e-6 relative (sign-invariant Frobenius) error of the truth.
// Every returned E satisfies det E = 0 and the trace constraint. The bounds are tighter than
// issue 16's (≤ 1 % failures, median ≤ −10): measured 0 failures of 10,000 and a median of −14.3
// (without e5.cpp's Gauss–Newton step: 0 failures, median −13.8, but constraint residuals up to
// 5e-7), so ≤ 0.1 % and ≤ −12 leave two digits of margin for other compilers and machines.
TEST(E5, StabilityRandomScenes) {
  const int n = instances_from_env(10000);
  std::mt19937_64 rng(5);
  std::vector<TwoViewModel> models;
  std::vector<double> logs;
  int failures = 0, nans = 0, bad_constraints = 0, hist[8] = {};
  long solutions = 0;
  double worst_constraint = 0.0;
  for (int k = 0; k < n; ++k) {
    const CalibratedScene s = random_scene(rng);
    const int count = radmatch::e5(s.x1, s.x2, &models);
    ASSERT_EQ(count, static_cast<int>(models.size()));
    solutions += count;
    if (!all_finite(models)) ++nans;
    for (const auto& m : models) {
      const double c = constraint_residual(m.M);
      worst_constraint = std::max(worst_constraint, c);
      if (!(c <= 1e-9)) ++bad_constraints;
      EXPECT_NEAR(m.M.norm(), 1.0, 1e-12);
    }
    const double err = best_error(models, s.E);
    if (!(err <= 1e-6)) ++failures;
    const double lg = std::log10(std::max(std::min(err, 1.0), 1e-18));
    logs.push_back(lg);
    ++hist[std::clamp(static_cast<int>(std::floor((lg + 16.0) / 2.0)), 0, 7)];
  }
  const double rate = double(failures) / n, med = median(logs);
  std::printf("e5: %d instances, failure rate %.4f (%d), median log10 relative E error %.2f, mean solutions %.2f, "
              "worst constraint residual %.2e\n",
              n, rate, failures, med, double(solutions) / n, worst_constraint);
  std::printf("log10 E error histogram: <=-14 %d | -14..-12 %d | -12..-10 %d | -10..-8 %d | -8..-6 %d | "
              "-6..-4 %d | >-4 %d\n",
              hist[0] + hist[1], hist[2], hist[3], hist[4], hist[5], hist[6], hist[7]);
  EXPECT_EQ(nans, 0);
  EXPECT_EQ(bad_constraints, 0);
  EXPECT_LE(rate, 0.001);
  EXPECT_LE(med, -12.0);
  EXPECT_LE(double(solutions) / n, 10.0);
}

// The focal-length overload on data-synth scenes (normalised points, f in normalised units).
TEST(E5, DataSynthScenesWithFocalLengths) {
  std::vector<TwoViewModel> models;
  int failures = 0;
  const int n = 500;
  for (int k = 0; k < n; ++k) {
    const SynthInstance si = make_synth(5, 0.0, 500000 + k);
    radmatch::e5(si.inst.x1, si.inst.x2, si.f1, si.f2, &models);
    EXPECT_TRUE(all_finite(models));
    if (!(best_error(models, si.inst.M) <= 1e-6)) ++failures;
  }
  std::printf("e5 on data-synth general scenes: %d failures of %d\n", failures, n);
  EXPECT_LE(failures, n / 100);
}

// Every solution satisfies the five epipolar constraints on the rays.
TEST(E5, SolutionsSatisfyTheEpipolarConstraints) {
  std::mt19937_64 rng(11);
  std::vector<TwoViewModel> models;
  for (int k = 0; k < 50; ++k) {
    const CalibratedScene s = random_scene(rng);
    ASSERT_GT(radmatch::e5(s.x1, s.x2, &models), 0);
    for (const auto& m : models) {
      for (int i = 0; i < 5; ++i) {
        const Eigen::Vector3d r1 = s.x1[i].homogeneous().normalized(), r2 = s.x2[i].homogeneous().normalized();
        EXPECT_LT(std::abs(r2.dot(m.M * r1)), 1e-9);
      }
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.M);
      EXPECT_LT(svd.singularValues()(2), 1e-9);
      EXPECT_NEAR(svd.singularValues()(0), svd.singularValues()(1), 1e-9);
    }
  }
}

TEST(E5, DegenerateSamplesGiveNoOrFiniteSolutions) {
  std::mt19937_64 rng(3);
  const CalibratedScene s = random_scene(rng);
  std::vector<TwoViewModel> models;
  // Fewer than 5 points.
  EXPECT_EQ(radmatch::e5(std::span(s.x1).first(4), std::span(s.x2).first(4), &models), 0);
  EXPECT_TRUE(models.empty());
  // Repeated point (rank 4): no solution.
  auto x1 = s.x1, x2 = s.x2;
  x1[1] = x1[0];
  x2[1] = x2[0];
  EXPECT_EQ(radmatch::e5(x1, x2, &models), 0);
  // All at one point.
  std::vector<Eigen::Vector2d> same(5, Eigen::Vector2d(0.1, -0.2));
  EXPECT_EQ(radmatch::e5(same, same, &models), 0);
  std::vector<Eigen::Vector2d> zero(5, Eigen::Vector2d::Zero());
  EXPECT_EQ(radmatch::e5(zero, zero, &models), 0);
  // NaN and Inf.
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    x1 = s.x1;
    x1[2].x() = bad;
    EXPECT_EQ(radmatch::e5(x1, s.x2, &models), 0);
    EXPECT_EQ(radmatch::e5(s.x1, s.x2, bad, 1.0, &models), 0);
  }
  // Bad focal lengths, zero rays.
  EXPECT_EQ(radmatch::e5(s.x1, s.x2, 0.0, 1.0, &models), 0);
  EXPECT_EQ(radmatch::e5(s.x1, s.x2, 1.0, -1.0, &models), 0);
  std::vector<Eigen::Vector3d> r1(5, Eigen::Vector3d::Zero()), r2(5, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(radmatch::e5(std::span<const Eigen::Vector3d>(r1), std::span<const Eigen::Vector3d>(r2), &models), 0);
  // Identical images (t = 0: every rank-2 E through the points fits, the system is degenerate):
  // no or finite solutions.
  radmatch::e5(s.x1, s.x1, &models);
  EXPECT_TRUE(all_finite(models));
  // Collinear points, points on a plane (not degenerate for E: the solutions must be finite).
  for (int i = 0; i < 5; ++i) {
    x1[i] = Eigen::Vector2d(-0.5 + 0.2 * i, 0.1 + 0.05 * i);
    x2[i] = Eigen::Vector2d(-0.4 + 0.18 * i, 0.2 - 0.03 * i);
  }
  radmatch::e5(x1, x2, &models);
  EXPECT_TRUE(all_finite(models));
  for (int k = 0; k < 20; ++k) {
    const SynthInstance si = [&] {
      radmatch::synth::SceneParams p;
      p.scene = SceneType::Plane;
      p.n = 5;
      p.seed = 700 + k;
      const auto sc = radmatch::synth::generate(p);
      SynthInstance o;
      o.f1 = sc.truth.focal1_px / sc.truth.cam1.scale;
      o.f2 = sc.truth.focal2_px / sc.truth.cam2.scale;
      for (const auto& c : sc.matches) {
        o.inst.x1.push_back(sc.truth.cam1.normalize(c.x1));
        o.inst.x2.push_back(sc.truth.cam2.normalize(c.x2));
      }
      return o;
    }();
    radmatch::e5(si.inst.x1, si.inst.x2, si.f1, si.f2, &models);
    EXPECT_TRUE(all_finite(models));
  }
  // Random garbage (no consistent geometry): finite solutions only.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    for (int i = 0; i < 5; ++i) {
      x1[i] = Eigen::Vector2d(u(rng), u(rng));
      x2[i] = Eigen::Vector2d(u(rng), u(rng));
    }
    const int c = radmatch::e5(x1, x2, &models);
    EXPECT_EQ(c, static_cast<int>(models.size()));
    EXPECT_LE(c, 10);
    EXPECT_TRUE(all_finite(models));
  }
}

// λ on the grid: the solution of that grid point is the truth (to 1e-6), with that λ.
TEST(E5Sampled, FindsTheTruthWhenLambdaIsOnTheGrid) {
  std::vector<TwoViewModel> models;
  for (const double lambda : radmatch::kSampledLambdas) {
    int failures = 0;
    const int n = 200;
    for (int k = 0; k < n; ++k) {
      const SynthInstance si = make_synth(5, lambda, 600000 + k);
      const int count = radmatch::e5_sampled_shared(si.inst.x1, si.inst.x2, si.f1, si.f2, &models);
      EXPECT_EQ(count, static_cast<int>(models.size()));
      EXPECT_LE(count, 30);
      EXPECT_TRUE(all_finite(models));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : models) {
        EXPECT_EQ(m.lambda1, m.lambda2);
        if (m.lambda1 == lambda) best = std::min(best, matrix_relative_error(m.M, si.inst.M));
      }
      if (!(best <= 1e-6)) ++failures;
    }
    std::printf("e5_sampled_shared, lambda %.2f: %d failures of %d\n", lambda, failures, n);
    EXPECT_LE(failures, n / 100) << "lambda " << lambda;
  }
  // Too few points, bad focal lengths.
  const SynthInstance si = make_synth(5, -0.15, 1);
  EXPECT_EQ(radmatch::e5_sampled_shared(std::span(si.inst.x1).first(4), std::span(si.inst.x2).first(4), si.f1,
                                        si.f2, &models),
            0);
  EXPECT_EQ(radmatch::e5_sampled_shared(si.inst.x1, si.inst.x2, 0.0, si.f2, &models), 0);
}

// The pose from E: among the solutions, the one closest to the truth gives the true R and the
// direction of t, with every point in front of both cameras.
TEST(RelativePose, FromTheEssentialMatrixOfNoiseFreeScenes) {
  std::mt19937_64 rng(17);
  std::vector<TwoViewModel> models;
  double worst_rot = 0.0, worst_t = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const CalibratedScene s = random_scene(rng, 5);
    radmatch::e5(s.x1, s.x2, &models);
    int best = -1;
    double best_err = std::numeric_limits<double>::infinity();
    for (int i = 0; i < static_cast<int>(models.size()); ++i) {
      const double e = matrix_relative_error(models[i].M, s.E);
      if (e < best_err) best_err = e, best = i;
    }
    ASSERT_GE(best, 0);
    if (!(best_err <= 1e-6)) continue;  // an E5 failure, counted in the stability test
    radmatch::RelativePose pose;
    ASSERT_EQ(radmatch::pose_from_essential(models[best].M, s.x1, s.x2, 1.0, 1.0, &pose), 5);
    const double rot = Eigen::AngleAxisd(pose.R * s.R.transpose()).angle();
    const double terr = (pose.t - s.t.normalized()).norm();
    worst_rot = std::max(worst_rot, rot);
    worst_t = std::max(worst_t, terr);
    EXPECT_LT(rot, 1e-8) << k;
    EXPECT_LT(terr, 1e-8) << k;
  }
  std::printf("pose from E: worst rotation error %.2e rad, worst |t - t_true| %.2e\n", worst_rot, worst_t);
  // The true pose from the true E, and degenerate input.
  radmatch::RelativePose pose;
  const CalibratedScene s = random_scene(rng, 5);
  EXPECT_EQ(radmatch::pose_from_essential(s.E, s.x1, s.x2, 1.0, 1.0, &pose), 5);
  EXPECT_LT(Eigen::AngleAxisd(pose.R * s.R.transpose()).angle(), 1e-12);
  EXPECT_EQ(radmatch::pose_from_essential(Eigen::Matrix3d::Zero(), s.x1, s.x2, 1.0, 1.0, &pose), 0);
  Eigen::Matrix3d nan = s.E;
  nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(radmatch::pose_from_essential(nan, s.x1, s.x2, 1.0, 1.0, &pose), 0);
}
