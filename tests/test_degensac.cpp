// DEGENSAC (robust/degeneracy.h): the H of F and three points, the test of a 7-point sample
// for a dominant plane, the completion by plane and parallax, and the whole estimate on
// data-synth's plane_parallax scenes with and without it.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "camera/division_model.h"
#include "data-synth/synth.h"
#include "geometry/pixel_error.h"
#include "pipeline/estimate_pipeline.h"
#include "robust/degeneracy.h"
#include "robust/two_view_estimator.h"
#include "solvers/registry.h"
#include "solvers/f7.h"

using namespace radmatch;

namespace {

struct SceneData {
  synth::Scene scene;
  TwoViewData data;
  std::vector<int> on_plane, off_plane;  // inlier indices
};

SceneData make_scene(uint64_t seed, double lambda1, double lambda2, double noise, double outliers,
                     double plane_fraction = 0.85, int n = 400) {
  synth::SceneParams p;
  p.scene = synth::SceneType::PlaneParallax;
  p.plane_fraction = plane_fraction;
  p.lambda1 = lambda1;
  p.lambda2 = lambda2;
  p.noise_px = noise;
  p.outlier_fraction = outliers;
  p.n = n;
  p.seed = seed;
  SceneData s{synth::generate(p), {}, {}, {}};
  s.data.s1 = s.scene.truth.cam1.scale;
  s.data.s2 = s.scene.truth.cam2.scale;
  for (const auto& m : s.scene.matches) {
    s.data.x1.push_back(s.scene.truth.cam1.normalize(m.x1));
    s.data.x2.push_back(s.scene.truth.cam2.normalize(m.x2));
  }
  s.off_plane = s.scene.truth.off_plane;
  std::vector<char> off(s.data.size(), 0);
  for (int i : s.off_plane) off[i] = 1;
  for (int i = 0; i < s.data.size(); ++i)
    if (s.scene.matches[i].inlier && !off[i]) s.on_plane.push_back(i);
  return s;
}

// F up to sign, both of unit norm.
double f_difference(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return std::min((a / a.norm() - b / b.norm()).norm(), (a / a.norm() + b / b.norm()).norm());
}

// A 7-point sample with `coplanar` of its points on the plane at random positions.
std::vector<int> mixed_sample(const SceneData& s, int coplanar, std::mt19937_64& rng) {
  std::vector<int> on = s.on_plane, off = s.off_plane;
  std::shuffle(on.begin(), on.end(), rng);
  std::shuffle(off.begin(), off.end(), rng);
  std::vector<int> sample(on.begin(), on.begin() + coplanar);
  sample.insert(sample.end(), off.begin(), off.begin() + (7 - coplanar));
  std::shuffle(sample.begin(), sample.end(), rng);
  return sample;
}

void gather(const SceneData& s, const std::vector<int>& sample, std::vector<Eigen::Vector2d>* a,
            std::vector<Eigen::Vector2d>* b) {
  a->clear();
  b->clear();
  for (int i : sample) {
    a->push_back(s.data.x1[i]);
    b->push_back(s.data.x2[i]);
  }
}

}  // namespace

TEST(Degensac, PlaneParallaxSceneHasTheAskedShareOffThePlane) {
  const SceneData s = make_scene(3, -0.2, -0.2, 0.0, 0.3, 0.85, 400);
  const int inliers = static_cast<int>(s.on_plane.size() + s.off_plane.size());
  EXPECT_EQ(inliers, 280);
  EXPECT_EQ(static_cast<int>(s.off_plane.size()), 280 - static_cast<int>(std::lround(0.85 * 280)));
  ASSERT_TRUE(s.scene.truth.F && s.scene.truth.H);
  const Eigen::Matrix3d H = *s.scene.truth.H, Hinv = H.inverse();
  for (int i : s.on_plane)
    EXPECT_LT(h_distance2(H, Hinv, -0.2, -0.2, s.data.x1[i], s.data.x2[i], s.data.s1, s.data.s2), 1e-12);
  for (int i : s.off_plane) {
    EXPECT_TRUE(s.scene.matches[i].inlier);
    EXPECT_LT(f_distance2(*s.scene.truth.F, -0.2, -0.2, s.data.x1[i], s.data.x2[i], s.data.s1, s.data.s2), 1e-12);
    EXPECT_GT(h_distance2(H, Hinv, -0.2, -0.2, s.data.x1[i], s.data.x2[i], s.data.s1, s.data.s2), 9.0);
  }
}

TEST(Degensac, HomographyFromFAndThreePlanePointsIsThePlanes) {
  const SceneData s = make_scene(5, -0.2, -0.3, 0.0, 0.0);
  const Eigen::Matrix3d F = *s.scene.truth.F;
  std::array<Eigen::Vector3d, 3> p1, p2;
  for (int j = 0; j < 3; ++j) {
    p1[j] = 2.5 * lift(s.data.x1[s.on_plane[j]], -0.2);  // any homogeneous scale
    p2[j] = -0.7 * lift(s.data.x2[s.on_plane[j]], -0.3);
  }
  const auto H = homography_from_fundamental(F, p1, p2);
  ASSERT_TRUE(H);
  EXPECT_LT(f_difference(*H, *s.scene.truth.H), 1e-8);
}

TEST(Degensac, FlagsSamplesWithFiveOrMoreCoplanarPoints) {
  std::mt19937_64 rng(7);
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const SceneData s = make_scene(seed, -0.2, -0.2, 0.0, 0.0);
    TwoViewModel truth{*s.scene.truth.F, -0.2, -0.2};
    std::vector<Eigen::Vector2d> a, b;
    for (int coplanar : {5, 6, 7})
      for (int k = 0; k < 10; ++k) {
        gather(s, mixed_sample(s, coplanar, rng), &a, &b);
        const auto plane = find_sample_plane(truth, a, b, s.data.s1, s.data.s2, 3.0);
        ASSERT_TRUE(plane) << "seed " << seed << ", " << coplanar << " coplanar";
        EXPECT_GE(plane->consistent, coplanar);
        // And for the models a solver gives on the sample (f7 on the points undistorted at the
        // true λ, as the sampled-λ generator does at its grid's λ's): with 5 on the plane one
        // of them is compatible with the plane's H (Chum et al.'s theorem: one F consistent with
        // the 7 is; here the true F) and flagged, the others fit the 7 points by another
        // cubic root and need not be; with 6 or 7 every one is.
        std::vector<Eigen::Vector2d> ua, ub;
        for (int j = 0; j < 7; ++j) {
          ua.push_back(*undistort(a[j], -0.2));
          ub.push_back(*undistort(b[j], -0.2));
        }
        std::vector<TwoViewModel> models;
        f7(ua, ub, &models);
        if (models.empty()) {  // 6 or 7 on a plane: the 7-point system itself is degenerate
          EXPECT_GE(coplanar, 6);
          continue;
        }
        int flagged = 0;
        for (TwoViewModel m : models) {
          m.lambda1 = m.lambda2 = -0.2;
          flagged += find_sample_plane(m, a, b, s.data.s1, s.data.s2, 3.0).has_value();
        }
        EXPECT_GE(flagged, 1) << "seed " << seed << ", " << coplanar << " coplanar";
        if (coplanar > 5) {
          EXPECT_EQ(flagged, static_cast<int>(models.size())) << "seed " << seed;
        }
      }
  }
}

TEST(Degensac, DoesNotFlagGeneralSamples) {
  std::mt19937_64 rng(11);
  int flagged = 0, tested = 0, flagged_two = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    // Every inlier off the plane: general depths.
    const SceneData s = make_scene(seed, -0.2, -0.2, 0.0, 0.0, 0.0);
    TwoViewModel truth{*s.scene.truth.F, -0.2, -0.2};
    std::vector<Eigen::Vector2d> a, b;
    for (int k = 0; k < 20; ++k, ++tested) {
      gather(s, mixed_sample(s, 0, rng), &a, &b);
      flagged += find_sample_plane(truth, a, b, s.data.s1, s.data.s2, 3.0).has_value();
    }
    // Four on the plane are not five.
    const SceneData s4 = make_scene(seed, -0.2, -0.2, 0.0, 0.0, 0.5);
    TwoViewModel truth4{*s4.scene.truth.F, -0.2, -0.2};
    for (int k = 0; k < 20; ++k) {
      gather(s4, mixed_sample(s4, 4, rng), &a, &b);
      flagged_two += find_sample_plane(truth4, a, b, s4.data.s1, s4.data.s2, 3.0).has_value();
    }
  }
  // A general sample is flagged when five of its points happen to lie within 3 px of one
  // plane's transfer: with a short baseline (0.5 units at depth 5) parallax is small, and that
  // happens (about one sample in ten here; then the sample is nearly degenerate indeed, and the
  // completion's model is kept only if it lowers the cost).
  EXPECT_LE(flagged, tested / 5) << flagged << " of " << tested;
  EXPECT_LE(flagged_two, tested / 4) << flagged_two << " of " << tested;
}

TEST(Degensac, PlaneAndTwoParallaxPointsGiveTheTrueF) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const double l1 = -0.2, l2 = -0.35;
    const SceneData s = make_scene(seed, l1, l2, 0.0, 0.0);
    // The plane from a degenerate sample of the true F (as the test finds it).
    std::mt19937_64 rng(seed);
    std::vector<Eigen::Vector2d> a, b;
    gather(s, mixed_sample(s, 5, rng), &a, &b);
    const auto plane = find_sample_plane(TwoViewModel{*s.scene.truth.F, l1, l2}, a, b, s.data.s1, s.data.s2, 3.0);
    ASSERT_TRUE(plane);
    const int i = s.off_plane[0], j = s.off_plane[1];
    const auto F = fundamental_from_plane_parallax(plane->H, lift(s.data.x1[i], l1), lift(s.data.x2[i], l2),
                                                   lift(s.data.x1[j], l1), lift(s.data.x2[j], l2));
    ASSERT_TRUE(F);
    EXPECT_LT(f_difference(*F, *s.scene.truth.F), 1e-6) << "seed " << seed;
    // A point on the plane has no parallax.
    const int k = s.on_plane[0];
    EXPECT_FALSE(fundamental_from_plane_parallax(plane->H, lift(s.data.x1[k], l1), lift(s.data.x2[k], l2),
                                                 lift(s.data.x1[i], l1), lift(s.data.x2[i], l2)));
  }
}

TEST(Degensac, CompletionFindsTheTrueFAmongOutliers) {
  const double l1 = -0.2, l2 = -0.35;
  const SceneData s = make_scene(9, l1, l2, 0.0, 0.3);
  const Eigen::Matrix3d H = *s.scene.truth.H;
  ParallaxOptions po;
  std::mt19937_64 rng(1), rng2(1);
  std::vector<int> scratch;
  const auto f = complete_by_parallax(H, H.inverse(), l1, l2, s.data, po, rng, &scratch);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->lambda1, l1);
  EXPECT_EQ(f->lambda2, l2);
  EXPECT_LT(f_difference(f->M, *s.scene.truth.F), 1e-6);
  // Deterministic for the generator's seed.
  const auto g = complete_by_parallax(H, H.inverse(), l1, l2, s.data, po, rng2, &scratch);
  ASSERT_TRUE(g);
  EXPECT_EQ(f->M, g->M);
}

namespace {

struct EndToEnd {
  double recall = 0.0;     // of the off-plane inliers
  double epi_off = 1e9;    // mean F distance of the true off-plane inliers, px
  int completions_kept = 0;
};

EndToEnd estimate(const SceneData& s, bool degensac, uint64_t seed) {
  EstimateOptions o;
  o.degeneracy_check = degensac;
  o.ransac.seed = seed;
  const FamilyResult r = estimate_family(s.data, {}, ModelKind::F, DistortionMode::Shared, o);
  EndToEnd e;
  if (!r.found) return e;
  e.completions_kept = r.completions_kept;
  std::vector<char> in(s.data.size(), 0);
  for (int i : r.inliers) in[i] = 1;
  int found = 0;
  double sum = 0.0;
  for (int i : s.off_plane) {
    found += in[i];
    sum += std::sqrt(std::min(1e6, f_distance2(r.model.M, r.model.lambda1, r.model.lambda2, s.data.x1[i],
                                               s.data.x2[i], s.data.s1, s.data.s2)));
  }
  e.recall = static_cast<double>(found) / s.off_plane.size();
  e.epi_off = sum / s.off_plane.size();
  return e;
}

}  // namespace

// λ = −0.2, 40 % outliers, σ = 0.5 px, 90 % of the inliers on the plane (30 off it of 500):
// without DEGENSAC the search often stops at an F of the plane and a wrong epipole.
TEST(Degensac, EndToEndRecoversTheOffPlaneInliers) {
  constexpr int kSeeds = 8;
  int good_with = 0, good_without = 0, kept = 0;
  double recall_with = 0.0, recall_without = 0.0;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const SceneData s = make_scene(seed, -0.2, -0.2, 0.5, 0.4, 0.90, 500);
    const EndToEnd with = estimate(s, true, seed), without = estimate(s, false, seed);
    recall_with += with.recall / kSeeds;
    recall_without += without.recall / kSeeds;
    good_with += with.recall >= 0.9 && with.epi_off < 1.0;
    good_without += without.recall >= 0.9 && without.epi_off < 1.0;
    kept += with.completions_kept > 0;
  }
  EXPECT_GE(good_with, kSeeds - 2) << good_with << " of " << kSeeds;
  EXPECT_GE(good_with, good_without + 3) << good_with << " vs " << good_without << " of " << kSeeds;
  EXPECT_GE(recall_with, 0.8);
  EXPECT_GT(recall_with, recall_without + 0.3) << recall_with << " vs " << recall_without;
  EXPECT_GE(kept, kSeeds / 2);
}

// Off, nothing is completed; on, a general scene's estimate is the same unless a completion
// lowered the cost (a sample can be nearly degenerate by chance), and as good.
TEST(Degensac, OffChangesNothingAndGeneralScenesAreUnaffected) {
  synth::SceneParams p;
  p.scene = synth::SceneType::General;
  p.lambda1 = p.lambda2 = -0.2;
  p.noise_px = 0.5;
  p.outlier_fraction = 0.4;
  p.n = 300;
  p.seed = 4;
  const synth::Scene sc = synth::generate(p);
  TwoViewData d;
  d.s1 = sc.truth.cam1.scale;
  d.s2 = sc.truth.cam2.scale;
  for (const auto& m : sc.matches) {
    d.x1.push_back(sc.truth.cam1.normalize(m.x1));
    d.x2.push_back(sc.truth.cam2.normalize(m.x2));
  }
  EstimateOptions on, off;
  off.degeneracy_check = false;
  const FamilyResult a = estimate_family(d, {}, ModelKind::F, DistortionMode::Shared, on);
  const FamilyResult b = estimate_family(d, {}, ModelKind::F, DistortionMode::Shared, off);
  ASSERT_TRUE(a.found && b.found);
  EXPECT_EQ(b.completions, 0);
  if (a.completions_kept == 0) {
    EXPECT_EQ(a.model.M, b.model.M);
    EXPECT_EQ(a.inliers, b.inliers);
  }
  EXPECT_GE(a.inliers.size() + 3, b.inliers.size());
}

// EstimatorSettings::final_inner (f9l for a shared λ in estimate_family): its 9-point models of
// the LO inliers are candidates in the final model's steps only. In the search's steps they would
// pre-empt the completion above on plane-dominated scenes (EndToEndRecoversTheOffPlaneInliers
// failed with them there).
TEST(Degensac, FinalInnerSolverServesTheFinalStepsOnly) {
  const SceneData s = make_scene(3, -0.2, -0.2, 0.5, 0.0, 0.5, 300);
  EstimatorSettings settings;
  settings.kind = ModelKind::F;
  settings.distortion = DistortionMode::Shared;
  settings.final_inner = find_solver("f9l");
  ASSERT_NE(settings.final_inner, nullptr);
  const TwoViewEstimator est(s.data, *find_solver("f7l_sampled"), settings);
  TwoViewModel truth;
  truth.M = *s.scene.truth.F;
  truth.lambda1 = truth.lambda2 = -0.2;
  const Hypothesis h = make_hypothesis(truth, ModelKind::F);
  std::vector<int> inliers;
  for (int i = 0; i < s.data.size(); ++i)
    if (s.scene.matches[i].inlier) inliers.push_back(i);
  std::vector<Hypothesis> search, final_steps;
  est.local_optimize(h, inliers, &search);
  est.local_optimize_final(h, inliers, &final_steps);
  EXPECT_EQ(search.size(), 1u);  // the refined model alone (no inner solver, no non-minimal one)
  EXPECT_GE(final_steps.size(), search.size() + settings.inner_samples);  // and the 9-point models
  // Those are exact fits to nine noisy inliers each, so spread, but models of this scene: some
  // have its λ.
  int near = 0;
  for (size_t j = 1; j < final_steps.size(); ++j) near += std::abs(final_steps[j].model.lambda1 + 0.2) < 0.05;
  EXPECT_GE(near, 2);
}
