// The oriented constraints (robust/oriented_constraints.h): the true F and H pass on every
// scene point in front of both cameras; F rejects a point behind a camera, H a sample with a
// triangle turned over;
// the estimator's hypotheses from contaminated samples are mostly dropped, those from
// outlier-free samples kept.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>
#include <vector>

#include "camera/division_model.h"
#include "data-synth/synth.h"
#include "geometry/matrix3.h"
#include "robust/oriented_constraints.h"
#include "robust/two_view_estimator.h"
#include "solvers/registry.h"

using namespace radmatch;

namespace {

struct Scene {
  synth::Scene scene;
  TwoViewData data;
  std::vector<int> inliers, all;
};

Scene make_scene(uint64_t seed, double noise, double outliers, synth::SceneType type = synth::SceneType::General) {
  synth::SceneParams p;
  p.scene = type;
  p.lambda1 = -0.2;
  p.lambda2 = -0.4;
  p.noise_px = noise;
  p.outlier_fraction = outliers;
  p.n = 300;
  p.seed = seed;
  Scene s{synth::generate(p), {}, {}, {}};
  s.data.s1 = s.scene.truth.cam1.scale;
  s.data.s2 = s.scene.truth.cam2.scale;
  for (size_t i = 0; i < s.scene.matches.size(); ++i) {
    s.data.x1.push_back(s.scene.truth.cam1.normalize(s.scene.matches[i].x1));
    s.data.x2.push_back(s.scene.truth.cam2.normalize(s.scene.matches[i].x2));
    s.all.push_back(static_cast<int>(i));
    if (s.scene.matches[i].inlier) s.inliers.push_back(static_cast<int>(i));
  }
  return s;
}

}  // namespace

TEST(EpipolarOrientation, TrueModelPassesOnEveryNoisyInlierOfManyScenes) {
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const Scene s = make_scene(seed, 0.5, 0.0);
    ASSERT_TRUE(s.scene.truth.F);
    EXPECT_TRUE(epipolar_orientation_consistent(*s.scene.truth.F, -0.2, -0.4, s.data.x1, s.data.x2)) << seed;
  }
}

// Points in front of two cameras (camera 2 = [R | t], moving forward past some of them),
// distorted by the division model, and one point in front of camera 1 and behind camera 2: it
// satisfies p2ᵀ F p1 = 0 (its image is a projection through camera 2's centre), but no real
// camera sees it.
TEST(EpipolarOrientation, RejectsAPointBehindTheSecondCamera) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(3.0, 6.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, 0.1, -2.0);
  const Eigen::Matrix3d F = skew(t) * R;  // on undistorted normalised points, focal 1
  const double l1 = -0.2, l2 = -0.35;
  auto image = [](const Eigen::Vector3d& X, double lambda) { return *distort(X.hnormalized(), lambda); };
  std::vector<Eigen::Vector2d> x1, x2;
  while (x1.size() < 6) {
    const Eigen::Vector3d X(u(rng), u(rng), depth(rng)), X2 = R * X + t;
    if (X2.z() <= 0.5 || X.hnormalized().norm() > 0.8 || X2.hnormalized().norm() > 0.8) continue;
    x1.push_back(image(X, l1));
    x2.push_back(image(X2, l2));
  }
  EXPECT_TRUE(epipolar_orientation_consistent(F, l1, l2, x1, x2));
  EXPECT_TRUE(epipolar_orientation_consistent(-F, l1, l2, x1, x2));  // F's sign is free

  const Eigen::Vector3d X(0.1, 0.05, 1.0), X2 = R * X + t;
  ASSERT_GT(X.z(), 0.0);
  ASSERT_LT(X2.z(), 0.0);
  x1.push_back(image(X, l1));
  x2.push_back(image(X2, l2));
  for (size_t i = 0; i < x1.size(); ++i)
    ASSERT_NEAR(lift(x2[i], l2).dot(F * lift(x1[i], l1)), 0.0, 1e-12) << i;
  EXPECT_FALSE(epipolar_orientation_consistent(F, l1, l2, x1, x2));
  EXPECT_FALSE(epipolar_orientation_consistent(-F, l1, l2, x1, x2));
  EXPECT_TRUE(epipolar_orientation_consistent(F, l1, l2, x1, x2, 1));  // one in the minority allowed
}

// A sampled-λ generator through the estimator (50 % outliers): of the hypotheses from samples
// with an outlier, the check drops more than `max_kept_share`; of outlier-free samples, the
// hypothesis with the most true inliers is kept in at least 98 % (for F the grid's λ is not the
// scene's, so a sample point may fall on the wrong side; one is allowed).
void expect_drops_contaminated_keeps_good(const char* solver_name, ModelKind kind, synth::SceneType type,
                                          double max_kept_share) {
  const SolverInfo* solver = find_solver(solver_name);
  ASSERT_NE(solver, nullptr);
  std::mt19937_64 rng(11);
  long contaminated = 0, contaminated_kept = 0, clean = 0, clean_best_kept = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene s = make_scene(seed, 0.5, 0.5, type);
    EstimatorSettings on;
    on.kind = kind;
    on.distortion = DistortionMode::Separate;
    EstimatorSettings off = on;
    off.orientation_check = false;
    const TwoViewEstimator with(s.data, *solver, on), without(s.data, *solver, off);
    std::vector<Hypothesis> kept, all;
    std::vector<int> sample(with.sample_size());
    for (int draw = 0; draw < 200; ++draw) {
      const bool outlier_free = draw % 2 == 0;
      const std::vector<int>& pool = outlier_free ? s.inliers : s.all;
      bool has_outlier = false;
      for (int& i : sample) {
        i = pool[rng() % pool.size()];
        has_outlier |= !s.scene.matches[i].inlier;
      }
      if (!outlier_free && !has_outlier) continue;
      with.generate(sample, &kept);
      without.generate(sample, &all);
      ASSERT_LE(kept.size(), all.size());
      if (!outlier_free) {
        contaminated += static_cast<long>(all.size());
        contaminated_kept += static_cast<long>(kept.size());
        continue;
      }
      if (all.empty()) continue;
      auto true_inliers = [&](const Hypothesis& h) {
        int c = 0;
        for (int i : s.inliers) c += without.residual2(h, i) < 4.0;
        return c;
      };
      int best = -1, best_kept = -1;
      for (const Hypothesis& h : all) best = std::max(best, true_inliers(h));
      for (const Hypothesis& h : kept) best_kept = std::max(best_kept, true_inliers(h));
      ++clean;
      clean_best_kept += best_kept == best;
    }
  }
  ASSERT_GT(contaminated, 500);
  ASSERT_GT(clean, 1000);
  EXPECT_LT(contaminated_kept, max_kept_share * contaminated) << contaminated_kept << " of " << contaminated;
  EXPECT_GE(clean_best_kept, 0.98 * clean) << clean_best_kept << " of " << clean;
}

TEST(EpipolarOrientation, EstimatorDropsMostContaminatedFHypothesesAndKeepsGoodOnes) {
  expect_drops_contaminated_keeps_good("f7l1l2_sampled", ModelKind::F, synth::SceneType::General, 0.5);
}

TEST(HomographyOrientation, EstimatorDropsContaminatedHHypothesesAndKeepsGoodOnes) {
  expect_drops_contaminated_keeps_good("h4l1l2_sampled", ModelKind::H, synth::SceneType::Plane, 0.4);
}

// The true H of plane scenes passes on every noisy inlier; a sample that turns one of its
// triangles over fails.
TEST(HomographyOrientation, TrueModelPassesAndAMirroredPointFails) {
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const Scene s = make_scene(seed, 0.5, 0.0, synth::SceneType::Plane);
    ASSERT_TRUE(s.scene.truth.H);
    EXPECT_TRUE(homography_orientation_consistent(*s.scene.truth.H, -0.2, -0.4, s.data.x1, s.data.x2)) << seed;
  }
  // Three points fixed and the fourth mirrored through the centre (image 2's p3 → −p3, across
  // the line through p0 and p1): the triangle (p0, p1, p3) turns over while (p0, p1, p2) does
  // not, so the sample's exact H (solver h4) needs both signs.
  const SolverInfo* h4 = find_solver("h4");
  ASSERT_NE(h4, nullptr);
  const std::vector<Eigen::Vector2d> x1 = {{0.1, 0.2}, {-0.3, 0.1}, {0.2, -0.4}, {0.3, 0.3}};
  std::vector<Eigen::Vector2d> x2 = x1;
  std::vector<TwoViewModel> solutions;
  ASSERT_EQ(h4->solve(x1, x2, &solutions), 1);
  EXPECT_TRUE(homography_orientation_consistent(solutions[0].M, 0.0, 0.0, x1, x2));
  x2[3] = -x2[3];
  ASSERT_EQ(h4->solve(x1, x2, &solutions), 1);
  for (size_t i = 0; i < x1.size(); ++i)
    ASSERT_NEAR((solutions[0].M * lift(x1[i], 0.0)).hnormalized().x(), x2[i].x(), 1e-9);
  EXPECT_FALSE(homography_orientation_consistent(solutions[0].M, 0.0, 0.0, x1, x2));
  EXPECT_FALSE(homography_orientation_consistent(-solutions[0].M, 0.0, 0.0, x1, x2));
}
