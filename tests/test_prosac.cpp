// PROSAC (robust/sampler.h, robust/ransac.h, the score plumbing of pipeline/estimate_pipeline.h):
// the sampler's schedule, RANSAC with PROSAC on data-synth scenes whose inliers score higher,
// and uniform sampling unchanged for a seed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "data-synth/synth.h"
#include "geometry/image_frame.h"
#include "io/errors.h"
#include "pipeline/estimate_pipeline.h"
#include "robust/ransac.h"
#include "robust/sampler.h"
#include "robust/two_view_estimator.h"
#include "solvers/registry.h"

using namespace radmatch;

namespace {

std::vector<int> shuffled_order(int n, uint64_t seed) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

// T'_n of Chum & Matas, computed independently: T_n = T_N C(n, m) / C(N, m) with binomials
// in logarithms, T'_m = 1, T'_{n+1} = T'_n + ⌈T_{n+1} − T_n⌉.
std::vector<double> schedule(int N, int m, double T_N) {
  auto log_choose = [](int n, int k) { return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0); };
  std::vector<double> Tp(N + 1, 0.0);
  Tp[m] = 1.0;
  for (int n = m; n < N; ++n) {
    const double a = T_N * std::exp(log_choose(n + 1, m) - log_choose(N, m));
    const double b = T_N * std::exp(log_choose(n, m) - log_choose(N, m));
    Tp[n + 1] = Tp[n] + std::ceil(a - b);
  }
  return Tp;
}

}  // namespace

TEST(ProsacSampler, SamplesAreDistinctWithinTheTopNAndHoldTheNthPoint) {
  const int N = 60, m = 4;
  const std::vector<int> order = shuffled_order(N, 1);
  std::vector<int> rank(N);
  for (int r = 0; r < N; ++r) rank[order[r]] = r;
  ProsacSampler s(order, m, 7, 2000.0);
  std::vector<int> sample(m);
  int last_n = m;
  for (int t = 1; t <= 5000; ++t) {
    s.sample(sample);
    const int n = s.subset_size();
    ASSERT_GE(n, last_n) << "the subset only grows";
    last_n = n;
    std::set<int> distinct(sample.begin(), sample.end());
    ASSERT_EQ(distinct.size(), static_cast<size_t>(m)) << "sample " << t;
    if (s.uniform()) continue;
    // m − 1 from the top n − 1 and the n-th point itself.
    for (int j = 0; j < m - 1; ++j) ASSERT_LT(rank[sample[j]], n - 1) << "sample " << t;
    ASSERT_EQ(rank[sample[m - 1]], n - 1) << "sample " << t;
  }
  EXPECT_TRUE(s.uniform()) << "uniform once T_N samples are drawn";
}

TEST(ProsacSampler, TheFirstSampleIsTheTopMAndNGrowsPerTheSchedule) {
  const int N = 200, m = 7;
  const double T_N = 200000.0;
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  ProsacSampler s(order, m, 3, T_N);
  std::vector<int> sample(m);
  s.sample(sample);
  std::sort(sample.begin(), sample.end());
  EXPECT_EQ(sample, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  const std::vector<double> Tp = schedule(N, m, T_N);
  for (int t = 2; t <= 30000; ++t) {
    s.sample(sample);
    // Sample t is from the smallest n with T'_n ≥ t.
    int n = m;
    while (n < N && Tp[n] < t) ++n;
    ASSERT_EQ(s.subset_size(), n) << "sample " << t;
  }
  // Early on n grows by one a sample; T_n ~ T_N (n/N)^7 slows it down.
  EXPECT_GT(s.subset_size(), 100);
  EXPECT_LT(s.subset_size(), N);
}

TEST(ProsacSampler, DeterministicForASeed) {
  const std::vector<int> order = shuffled_order(100, 2);
  ProsacSampler a(order, 5, 11), b(order, 5, 11), c(order, 5, 12);
  std::vector<int> sa(5), sb(5), sc(5);
  bool differs = false;
  for (int t = 0; t < 3000; ++t) {
    a.sample(sa);
    b.sample(sb);
    c.sample(sc);
    ASSERT_EQ(sa, sb);
    differs = differs || sa != sc;
  }
  EXPECT_TRUE(differs);
}

TEST(ProsacSampler, RefusesAnOrderThatIsNotAPermutation) {
  EXPECT_THROW(ProsacSampler(std::vector<int>{0, 1, 1, 3}, 2, 0), std::invalid_argument);
  EXPECT_THROW(ProsacSampler(std::vector<int>{0, 1, 2}, 4, 0), std::invalid_argument);
  EXPECT_THROW(ProsacSampler(std::vector<int>{0, 1, 5}, 2, 0), std::invalid_argument);
}

namespace {

// A 2-D line among outliers, with no local optimisation: uniform sampling must give exactly
// what it gave before PROSAC existed (the values below were recorded on main at 02db3c8).
struct LineEstimator {
  using Model = Eigen::Vector3d;
  std::vector<Eigen::Vector2d> pts;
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
  void local_optimize(const Model&, std::span<const int>, std::vector<Model>* out) const { out->clear(); }
};

}  // namespace

TEST(Ransac, UniformSamplingUnchangedForASeed) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-100, 100);
  std::normal_distribution<double> g(0, 0.2);
  LineEstimator e;
  for (int i = 0; i < 60; ++i) {
    const double t = u(rng);
    e.pts.emplace_back(t, 0.5 * t + 10 + g(rng));
  }
  for (int i = 0; i < 240; ++i) e.pts.emplace_back(u(rng), u(rng));
  RansacOptions opt;
  opt.threshold = 0.6;
  opt.seed = 13;
  const auto r = ransac(e, opt);
  EXPECT_FALSE(r.prosac);
  EXPECT_EQ(r.iterations, 159);
  EXPECT_EQ(r.inliers.size(), 62u);
  EXPECT_DOUBLE_EQ(r.model.x(), -0.44827540296559587);
  EXPECT_DOUBLE_EQ(r.model.y(), 0.89389549897962484);
  EXPECT_DOUBLE_EQ(r.model.z(), -8.9730743915204361);
  EXPECT_DOUBLE_EQ(r.cost, 88.601454405394335);
}

namespace {

struct Problem {
  synth::Scene scene;
  TwoViewData data;
  std::vector<double> scores;  // inlier-correlated: N(0.6, 0.2) for inliers, N(0.4, 0.2) for outliers
  int true_inliers = 0;
};

Problem make_problem(synth::SceneType type, double outliers, int n, uint64_t seed) {
  synth::SceneParams p;
  p.scene = type;
  p.lambda1 = p.lambda2 = -0.2;
  p.noise_px = 0.5;
  p.outlier_fraction = outliers;
  p.n = n;
  p.seed = seed;
  Problem pr{synth::generate(p), {}, {}, 0};
  const ImageFrame f1 = ImageFrame::for_image(p.width1, p.height1), f2 = ImageFrame::for_image(p.width2, p.height2);
  pr.data.s1 = f1.scale;
  pr.data.s2 = f2.scale;
  std::mt19937_64 rng(seed + 100);
  std::normal_distribution<double> g(0.0, 0.2);
  for (const auto& c : pr.scene.matches) {
    pr.data.x1.push_back((c.x1 - f1.center) / f1.scale);
    pr.data.x2.push_back((c.x2 - f2.center) / f2.scale);
    pr.scores.push_back((c.inlier ? 0.6 : 0.4) + g(rng));
    pr.true_inliers += c.inlier;
  }
  return pr;
}

struct Outcome {
  int found_at = 0, iterations = 0, true_inliers_found = 0;
};

Outcome run(const Problem& pr, ModelKind kind, bool prosac, uint64_t seed, int max_iterations = 10000) {
  const SolverInfo& solver = default_solver(kind, DistortionMode::Shared);
  EstimatorSettings s;
  s.kind = kind;
  s.distortion = DistortionMode::Shared;
  s.threshold_px = kind == ModelKind::F ? 2.0 : 3.0;
  TwoViewEstimator est(pr.data, solver, s);
  RansacOptions o;
  o.threshold = s.threshold_px;
  o.seed = seed;
  o.max_iterations = max_iterations;
  if (prosac) o.quality_order = quality_order(pr.scores, seed);
  const auto r = ransac(est, o);
  EXPECT_EQ(r.prosac, prosac);
  Outcome out{r.found_at, r.iterations, 0};
  for (int i : r.inliers) out.true_inliers_found += pr.scene.matches[i].inlier;
  return out;
}

}  // namespace

// H on a plane with 80 % outliers: PROSAC draws the sample of the final model in far fewer
// iterations than uniform sampling, and finds the same model.
TEST(Prosac, FindsTheHomographyInFarFewerIterationsAt80PercentOutliers) {
  long prosac_found_at = 0, uniform_found_at = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const Problem pr = make_problem(synth::SceneType::Plane, 0.8, 500, seed);
    const Outcome p = run(pr, ModelKind::H, true, seed), u = run(pr, ModelKind::H, false, seed);
    // (RANSAC's model, before any final refinement.)
    EXPECT_GE(p.true_inliers_found, 0.85 * pr.true_inliers) << "seed " << seed;
    EXPECT_GE(u.true_inliers_found, 0.85 * pr.true_inliers) << "seed " << seed;
    prosac_found_at += p.found_at;
    uniform_found_at += u.found_at;
  }
  std::printf("H, 80 %% outliers: best sample at iteration %ld (PROSAC) vs %ld (uniform), summed over 6 seeds\n",
              prosac_found_at, uniform_found_at);
  EXPECT_LE(2 * prosac_found_at, uniform_found_at);
}

// With a cap far below what uniform sampling needs at 80 % outliers (w⁴ = 1/625), PROSAC
// still finds the plane; uniform sampling mostly does not.
TEST(Prosac, FindsTheHomographyUnderASmallIterationCap) {
  int prosac_ok = 0, uniform_ok = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const Problem pr = make_problem(synth::SceneType::Plane, 0.8, 500, seed + 20);
    prosac_ok += run(pr, ModelKind::H, true, seed, 60).true_inliers_found >= 0.9 * pr.true_inliers;
    uniform_ok += run(pr, ModelKind::H, false, seed, 60).true_inliers_found >= 0.9 * pr.true_inliers;
  }
  EXPECT_GE(prosac_ok, 7);
  EXPECT_LE(uniform_ok, 4);
}

// F (seven-point samples) at 50 % outliers.
TEST(Prosac, FindsTheFundamentalMatrixSoonerAt50PercentOutliers) {
  long prosac_found_at = 0, uniform_found_at = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Problem pr = make_problem(synth::SceneType::General, 0.5, 400, seed);
    const Outcome p = run(pr, ModelKind::F, true, seed), u = run(pr, ModelKind::F, false, seed);
    EXPECT_GE(p.true_inliers_found, 0.9 * pr.true_inliers) << "seed " << seed;
    prosac_found_at += p.found_at;
    uniform_found_at += u.found_at;
  }
  std::printf("F, 50 %% outliers: best sample at iteration %ld (PROSAC) vs %ld (uniform), summed over 4 seeds\n",
              prosac_found_at, uniform_found_at);
  EXPECT_LE(2 * prosac_found_at, uniform_found_at);
}

TEST(Prosac, QualityOrderIsByDecreasingScoreWithTiesShuffledBySeed) {
  EXPECT_TRUE(quality_order({}, 0).empty());
  EXPECT_TRUE(quality_order({0.5, 0.5, 0.5}, 0).empty()) << "all equal: no information, uniform sampling";
  EXPECT_EQ(quality_order({0.1, 0.9, 0.5, -2.0}, 0), (std::vector<int>{1, 2, 0, 3}));
  EXPECT_THROW(quality_order({0.1, NAN}, 0), InputError);
  // 100 tied scores above one lower score: the ties in a seed's random order, the same again.
  std::vector<double> s(101, 1.0);
  s[100] = 0.0;
  const auto a = quality_order(s, 1), b = quality_order(s, 1), c = quality_order(s, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.back(), 100);
  std::vector<int> first(a.begin(), a.begin() + 100);
  std::vector<int> identity(100);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_NE(first, identity);
}

namespace {

EstimateInput input_of(const Problem& pr) {
  EstimateInput in;
  const synth::SceneParams& p = pr.scene.truth.params;
  static_cast<ImageFrame&>(in.image1) = ImageFrame::for_image(p.width1, p.height1);
  static_cast<ImageFrame&>(in.image2) = ImageFrame::for_image(p.width2, p.height2);
  for (const auto& c : pr.scene.matches) {
    in.x1.push_back(c.x1);
    in.x2.push_back(c.x2);
  }
  return in;
}

}  // namespace

// The pipeline: scores → PROSAC for F on all matches and for H on F's inliers (a subset,
// whose order is mapped to its own indices); the same estimate for a seed; no scores →
// uniform, as before.
TEST(Prosac, EstimateTwoViewSamplesByTheScores) {
  const Problem pr = make_problem(synth::SceneType::Plane, 0.6, 400, 5);
  EstimateInput in = input_of(pr);
  EstimateOptions o;
  o.model = ModelRequest::FH;
  o.ransac.seed = 3;
  const TwoViewEstimate uniform = estimate_two_view(in, o);
  EXPECT_EQ(uniform.sampling, Sampling::Uniform);
  in.scores = pr.scores;
  const TwoViewEstimate a = estimate_two_view(in, o), b = estimate_two_view(in, o);
  EXPECT_EQ(a.sampling, Sampling::Prosac);
  ASSERT_TRUE(a.model(ModelKind::F) && a.model(ModelKind::H));
  EXPECT_EQ(a.model(ModelKind::F)->inlier_indices, b.model(ModelKind::F)->inlier_indices);
  EXPECT_EQ(a.model(ModelKind::H)->inlier_indices, b.model(ModelKind::H)->inlier_indices);
  EXPECT_EQ(a.model(ModelKind::H)->iterations, b.model(ModelKind::H)->iterations);
  int true_h = 0;
  for (int i : a.model(ModelKind::H)->inlier_indices) true_h += pr.scene.matches[i].inlier;
  EXPECT_GE(true_h, 0.9 * pr.true_inliers);
  EXPECT_LE(a.model(ModelKind::H)->inliers - true_h, 5);
  in.scores.pop_back();
  EXPECT_THROW(estimate_two_view(in, o), InputError);
}
