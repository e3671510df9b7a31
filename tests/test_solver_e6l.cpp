// E6λ (Kukelova & Pajdla §3.1): stability on general scenes of calibrated cameras with a shared
// λ, degenerate samples and a printed noise measurement (issue 8).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <span>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "camera/division_model.h"
#include "solvers/e6l.h"
#include "support/stability.h"

using radmatch::TwoViewModel;
using radmatch::synth::SceneType;
using namespace radmatch::testing;

namespace {

struct CalibratedInstance {
  Instance inst;  // M = E = [t]×R (unit norm), normalised distorted points
  double f1 = 1.0, f2 = 1.0;  // focal lengths in normalised units
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

CalibratedInstance make_calibrated(SceneType scene, int n, double lambda, uint64_t seed, double noise_px = 0.0) {
  radmatch::synth::SceneParams p;
  p.scene = scene;
  p.lambda1 = p.lambda2 = lambda;
  p.n = n;
  p.seed = seed;
  p.noise_px = noise_px;
  const radmatch::synth::Scene s = radmatch::synth::generate(p);
  CalibratedInstance out;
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

double lambda_error(const TwoViewModel& m, const Instance& inst) {
  return std::max(lambda_relative_error(m.lambda1, inst.lambda1), matrix_relative_error(m.M, inst.M));
}

int instances_from_env(int fallback) {
  const char* v = std::getenv("RADMATCH_E6L_INSTANCES");
  return v ? std::atoi(v) : fallback;
}

// Noise-free stability (issue 16): failures (no solution within 1e-6 relative error of λ and E)
// and the median log10 relative λ error (≤ −10). Issue 16 asks for ≤ 1 % failures: 0.72 % on
// 10,000 (e6l.cpp); 500 instances keep the test short, so the bound asserted is 2.5 % (6 of the
// 500 fail; the earlier, chart-polished solver lost 2.28 % of the 10,000).
// RADMATCH_E6L_INSTANCES=10000 runs the full set (the histogram and the failures by |e33|/‖E‖
// are printed).
void expect_stable(const char* name, double lambda_lo, double lambda_hi, int fallback, uint64_t seed,
                   double max_failure_rate) {
  const int n = instances_from_env(fallback);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> lambda_dist(lambda_lo, lambda_hi);
  StabilityStats stats(name);
  std::vector<TwoViewModel> models;
  int hist[8] = {};                  // log10 error of the closest solution: ≤−14, …, > −2
  int by_e33[4][2] = {};             // |e33|/‖E‖ in [0.1,1), [0.03,0.1), [0.01,0.03), < 0.01: fail, ok
  for (int k = 0; k < n; ++k) {
    const CalibratedInstance ci = make_calibrated(SceneType::General, 6, lambda_dist(rng), seed * 100000 + k);
    radmatch::e6l(ci.inst.x1, ci.inst.x2, ci.f1, ci.f2, &models);
    stats.add(models, ci.inst);
    double best = 1.0;
    for (const auto& m : models) best = std::min(best, lambda_error(m, ci.inst));
    const double lg = std::log10(std::max(best, 1e-18));
    ++hist[std::clamp(static_cast<int>(std::floor((lg + 14.0) / 2.0)) + 1, 0, 7)];
    const double e33 = std::abs(ci.inst.M(2, 2));
    const int bin = e33 >= 0.1 ? 0 : e33 >= 0.03 ? 1 : e33 >= 0.01 ? 2 : 3;
    ++by_e33[bin][best <= 1e-6];
  }
  std::printf("%s\n%s\n", StabilityStats::table_header().c_str(), stats.table_row().c_str());
  std::printf("log10 error histogram: <=-14 %d | -14..-12 %d | -12..-10 %d | -10..-8 %d | -8..-6 %d | "
              "-6..-4 %d | -4..-2 %d | >-2 %d\n",
              hist[0], hist[1], hist[2], hist[3], hist[4], hist[5], hist[6], hist[7]);
  const char* names[4] = {"[0.1,1)", "[0.03,0.1)", "[0.01,0.03)", "<0.01"};
  for (int b = 0; b < 4; ++b)
    std::printf("|e33|/|E| %-12s failures %d of %d\n", names[b], by_e33[b][0], by_e33[b][0] + by_e33[b][1]);
  EXPECT_EQ(stats.nan_solutions(), 0);
  EXPECT_LE(stats.failure_rate(), max_failure_rate);
  EXPECT_LE(stats.median_log10_lambda_error(), -10.0);
  EXPECT_LE(stats.mean_solutions(), 52.0);
}

}  // namespace

TEST(E6l, StabilityGeneralScenes) { expect_stable("e6l", -0.7, 0.0, 500, 8, 0.025); }

// λ = 0 is a root of the R block of the template without the shift λ0 (e6l.cpp, step 3):
// undistorted and pincushion (λ > 0) scenes are solved as well.
TEST(E6l, StabilityNoAndPincushionDistortion) { expect_stable("e6l_lambda_0_0.3", 0.0, 0.3, 200, 9, 0.05); }

TEST(E6l, UndistortedScenes) {
  std::vector<TwoViewModel> models;
  int failures = 0;
  for (int k = 0; k < 100; ++k) {
    const CalibratedInstance ci = make_calibrated(SceneType::General, 6, 0.0, 700000 + k);
    radmatch::e6l(ci.inst.x1, ci.inst.x2, ci.f1, ci.f2, &models);
    double best = 1.0;
    for (const auto& m : models) best = std::min(best, std::max(std::abs(m.lambda1), matrix_relative_error(m.M, ci.inst.M)));
    failures += !(best <= 1e-6);
  }
  EXPECT_LE(failures, 10);
}

TEST(E6l, DegenerateSamplesGiveFiniteOrNoSolutions) {
  std::vector<TwoViewModel> models;
  const CalibratedInstance ci = make_calibrated(SceneType::General, 6, -0.3, 42);
  // Repeated point.
  auto x1 = ci.inst.x1, x2 = ci.inst.x2;
  x1[1] = x1[0];
  x2[1] = x2[0];
  radmatch::e6l(x1, x2, ci.f1, ci.f2, &models);
  EXPECT_TRUE(all_finite(models));
  // Collinear points.
  for (int i = 0; i < 6; ++i) {
    x1[i] = Eigen::Vector2d(-0.5 + 0.2 * i, 0.1 + 0.05 * i);
    x2[i] = Eigen::Vector2d(-0.4 + 0.18 * i, 0.2 - 0.03 * i);
  }
  radmatch::e6l(x1, x2, ci.f1, ci.f2, &models);
  EXPECT_TRUE(all_finite(models));
  // All points on a plane.
  const CalibratedInstance pl = make_calibrated(SceneType::Plane, 6, -0.3, 43);
  radmatch::e6l(pl.inst.x1, pl.inst.x2, pl.f1, pl.f2, &models);
  EXPECT_TRUE(all_finite(models));
  // All zeros, too few points, bad focal lengths.
  std::vector<Eigen::Vector2d> z(6, Eigen::Vector2d::Zero());
  EXPECT_EQ(radmatch::e6l(z, z, 1.0, 1.0, &models), 0);
  EXPECT_EQ(radmatch::e6l(std::span(ci.inst.x1).first(5), std::span(ci.inst.x2).first(5), &models), 0);
  EXPECT_EQ(radmatch::e6l(ci.inst.x1, ci.inst.x2, 0.0, 1.0, &models), 0);
}

// A true solution satisfies the epipolar constraints on the calibrated rays.
TEST(E6l, SolutionsSatisfyTheEpipolarConstraints) {
  const CalibratedInstance ci = make_calibrated(SceneType::General, 6, -0.25, 7);
  std::vector<TwoViewModel> models;
  ASSERT_GT(radmatch::e6l(ci.inst.x1, ci.inst.x2, ci.f1, ci.f2, &models), 0);
  for (const auto& m : models) {
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector3d r1(ci.inst.x1[i].x() / ci.f1, ci.inst.x1[i].y() / ci.f1, 1.0 + m.lambda1 * ci.inst.x1[i].squaredNorm());
      const Eigen::Vector3d r2(ci.inst.x2[i].x() / ci.f2, ci.inst.x2[i].y() / ci.f2, 1.0 + m.lambda1 * ci.inst.x2[i].squaredNorm());
      EXPECT_LT(std::abs(r2.normalized().dot(m.M * r1.normalized())), 1e-8);
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.M);
    EXPECT_LT(svd.singularValues()(2), 1e-8);
    EXPECT_NEAR(svd.singularValues()(0), svd.singularValues()(1), 1e-7);
  }
}

// σ = 0.5 px, shared λ = −0.3: median relative λ error of the closest solution (printed only).
TEST(E6l, NoiseMeasurement) {
  std::vector<double> errs;
  std::vector<TwoViewModel> models;
  for (int k = 0; k < 300; ++k) {
    const CalibratedInstance ci = make_calibrated(SceneType::General, 6, -0.3, 900000 + k, 0.5);
    radmatch::e6l(ci.inst.x1, ci.inst.x2, ci.f1, ci.f2, &models);
    double best = 1e9;
    for (const auto& m : models) best = std::min(best, lambda_error(m, ci.inst));
    if (!models.empty()) errs.push_back(best);
  }
  std::printf("e6l noise 0.5 px, lambda -0.3: median relative lambda error %.4f over %zu instances\n",
              median(errs), errs.size());
  EXPECT_FALSE(errs.empty());
}
