// The generic LO-RANSAC template on a problem with a known answer: a 2-D line among outliers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "robust/ransac.h"
#include "robust/sampler.h"

namespace {

// Line a·x + b·y + c = 0 with a² + b² = 1.
struct LineEstimator {
  using Model = Eigen::Vector3d;
  std::vector<Eigen::Vector2d> pts;
  mutable int lo_calls = 0;
  int sample_size() const { return 2; }
  int num_data() const { return static_cast<int>(pts.size()); }
  void generate(std::span<const int> s, std::vector<Model>* out) const {
    out->clear();
    const Eigen::Vector2d d = pts[s[1]] - pts[s[0]];
    if (d.norm() < 1e-12) return;
    const Eigen::Vector2d n(-d.y() / d.norm(), d.x() / d.norm());
    out->push_back(Model(n.x(), n.y(), -n.dot(pts[s[0]])));
  }
  double residual2(const Model& m, int i) const {
    const double r = m.x() * pts[i].x() + m.y() * pts[i].y() + m.z();
    return r * r;
  }
  // Total least squares on the inliers.
  void local_optimize(const Model&, std::span<const int> in, std::vector<Model>* out) const {
    ++lo_calls;
    out->clear();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : in) mean += pts[i];
    mean /= static_cast<double>(in.size());
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (int i : in) C += (pts[i] - mean) * (pts[i] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Vector2d n = es.eigenvectors().col(0);
    out->push_back(Model(n.x(), n.y(), -n.dot(mean)));
  }
};

LineEstimator make_data(int n_in, int n_out, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-100, 100);
  std::normal_distribution<double> g(0, noise);
  LineEstimator e;
  for (int i = 0; i < n_in; ++i) {
    const double t = u(rng);
    e.pts.emplace_back(t, 0.5 * t + 10 + g(rng));  // y = x/2 + 10
  }
  for (int i = 0; i < n_out; ++i) e.pts.emplace_back(u(rng), u(rng));
  return e;
}

}  // namespace

TEST(Ransac, FindsTheLineAndItsInliers) {
  const LineEstimator e = make_data(100, 300, 0.1, 1);
  radmatch::RansacOptions opt;
  opt.threshold = 0.5;
  opt.seed = 5;
  const auto r = radmatch::ransac(e, opt);
  ASSERT_TRUE(r.found);
  const Eigen::Vector3d m = r.model / -r.model.y();  // y = m.x x + m.z
  EXPECT_NEAR(m.x(), 0.5, 0.01);
  EXPECT_NEAR(m.z(), 10.0, 0.1);
  int true_in = 0;
  for (int i : r.inliers) true_in += i < 100;
  EXPECT_GE(true_in, 98);
  EXPECT_LE(static_cast<int>(r.inliers.size()) - true_in, 5);
  EXPECT_GT(e.lo_calls, 0);
  // Adaptive termination: 25 % inliers, m = 2 → about 108 iterations at 0.999, far below the cap.
  EXPECT_LT(r.iterations, 1000);
}

TEST(Ransac, SameSeedSameResult) {
  const LineEstimator e = make_data(50, 150, 0.2, 2);
  radmatch::RansacOptions opt;
  opt.threshold = 0.6;
  opt.seed = 11;
  const auto a = radmatch::ransac(e, opt), b = radmatch::ransac(e, opt);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.model, b.model);
}

TEST(Ransac, TooFewPointsFindsNothing) {
  LineEstimator e;
  e.pts = {Eigen::Vector2d(1, 1)};
  const auto r = radmatch::ransac(e, radmatch::RansacOptions{});
  EXPECT_FALSE(r.found);
}

TEST(Ransac, IterationsNeededFollowsTheFormula) {
  // log(1 − 0.999) / log(1 − 0.5⁹) = 3533.3
  EXPECT_EQ(radmatch::ransac_iterations_needed(250, 500, 9, 0.999, 100000), 3534);
  EXPECT_EQ(radmatch::ransac_iterations_needed(500, 500, 9, 0.999, 100000), 0);
  EXPECT_EQ(radmatch::ransac_iterations_needed(1, 500, 9, 0.999, 777), 777);
}

TEST(Sampler, DrawsDistinctIndicesInRange) {
  radmatch::UniformSampler s(10, 3);
  std::vector<int> sample(9), counts(10, 0);
  for (int k = 0; k < 2000; ++k) {
    s.sample(sample);
    std::vector<int> sorted = sample;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
    for (int i : sample) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, 10);
      ++counts[i];
    }
  }
  for (int c : counts) EXPECT_NEAR(c, 1800, 120);  // each index in 9/10 of the samples
}

TEST(Ransac, MinInliersOfInterestStopsEarlyOnlyWhenNoSuchModelIsFound) {
  radmatch::RansacOptions opt;
  opt.threshold = 0.5;
  opt.seed = 3;
  opt.max_iterations = 5000;
  // No line at all: without a floor the search runs towards the cap; with "at least half
  // the points" it stops after ⌈log(0.001) / log(1 - 0.5²)⌉ = 25 iterations.
  const LineEstimator noise = make_data(0, 200, 0.0, 4);
  EXPECT_GT(radmatch::ransac(noise, opt).iterations, 1000);
  opt.min_inliers_of_interest = 100;
  EXPECT_LE(radmatch::ransac(noise, opt).iterations, 25);
  // A line with 60 % of the points is still found, with all its inliers.
  const LineEstimator line = make_data(120, 80, 0.1, 5);
  const auto r = radmatch::ransac(line, opt);
  ASSERT_TRUE(r.found);
  int true_in = 0;
  for (int i : r.inliers) true_in += i < 120;
  EXPECT_GE(true_in, 118);
}

// 1 − (1 − wᵐ)^k: the road-camera H of 16 inliers in 148 after 10,000 samples of 5 had a 14 %
// chance of one clean sample; all inliers make it certain, none impossible, more samples raise it.
TEST(Ransac, CleanSampleProbability) {
  using radmatch::clean_sample_probability;
  EXPECT_NEAR(clean_sample_probability(16, 148, 5, 10000), 1.0 - std::pow(1.0 - std::pow(16.0 / 148, 5), 10000), 1e-12);
  EXPECT_NEAR(clean_sample_probability(16, 148, 5, 10000), 0.14, 0.01);
  EXPECT_DOUBLE_EQ(clean_sample_probability(100, 100, 9, 1), 1.0);
  EXPECT_DOUBLE_EQ(clean_sample_probability(0, 100, 5, 1000), 0.0);
  EXPECT_LT(clean_sample_probability(30, 100, 9, 1000), clean_sample_probability(30, 100, 9, 10000));
}

namespace {

// Model m: the data below index m are its inliers (residual 0), the rest outliers; every sample
// gives m = 100 and each local optimisation multiplies m by `growth`, so each of its steps
// improves the score and grows the inlier set by that factor.
struct LadderEstimator {
  using Model = double;
  double growth = 1.5;
  mutable int lo_calls = 0;
  int sample_size() const { return 1; }
  int num_data() const { return 1000; }
  void generate(std::span<const int>, std::vector<Model>* out) const { *out = {100.0}; }
  double residual2(const Model& m, int i) const { return i < m ? 0.0 : 1e6; }
  void local_optimize(const Model& m, std::span<const int>, std::vector<Model>* out) const {
    ++lo_calls;
    *out = {std::min(1000.0, std::floor(m * growth))};
  }
};

int lo_steps(double growth, double growth_to_continue) {
  LadderEstimator e;
  e.growth = growth;
  radmatch::RansacOptions opt;
  opt.threshold = 1.0;
  opt.max_iterations = 1;
  opt.max_local_steps = 3;
  opt.local_growth_to_continue = growth_to_continue;
  opt.final_local_steps = 0;
  const auto r = radmatch::ransac(e, opt);
  EXPECT_TRUE(r.found);
  return e.lo_calls;
}

}  // namespace

// During the search LO goes on to its next step only while the inlier set grows by the share
// asked for; with none asked for, while the score improves.
TEST(Ransac, LocalOptimisationContinuesWhileTheInliersGrow) {
  EXPECT_EQ(lo_steps(1.5, 0.1), 3);   // +50 % per step: all three steps
  EXPECT_EQ(lo_steps(1.05, 0.1), 1);  // +5 %: one step, then stop
  EXPECT_EQ(lo_steps(1.05, 0.0), 3);  // any improvement continues
}

namespace {

// The ladder with a final-phase local optimisation that climbs twice as fast.
struct LadderWithFinal : LadderEstimator {
  mutable int final_calls = 0;
  void local_optimize_final(const Model& m, std::span<const int>, std::vector<Model>* out) const {
    ++final_calls;
    *out = {std::min(1000.0, std::floor(m * 2.0 * growth))};
  }
};

}  // namespace

// An estimator's local_optimize_final serves the final model's steps (final_local_steps), and
// only those; the search's steps stay local_optimize's. Its better candidates are kept.
TEST(Ransac, FinalLocalOptimisationUsesTheEstimatorsFinalHook) {
  LadderWithFinal e;
  e.growth = 1.05;
  radmatch::RansacOptions opt;
  opt.threshold = 1.0;
  opt.max_iterations = 1;
  opt.max_local_steps = 1;
  opt.final_local_steps = 2;
  const auto r = radmatch::ransac(e, opt);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(e.lo_calls, 1);     // the search's one step
  EXPECT_EQ(e.final_calls, 2);  // the final steps
  EXPECT_EQ(r.inliers.size(), static_cast<size_t>(std::floor(std::floor(std::floor(100 * 1.05) * 2.1) * 2.1)));
}
