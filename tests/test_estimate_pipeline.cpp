// The robust layer end to end on data-synth scenes (pipeline/estimate_pipeline.h): λ, inliers,
// the seed score and the model selection, against the ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/lambda_checks.h"
#include "solvers/registry.h"
#include "solvers/sampled_lambda.h"
#include "io/errors.h"

using namespace radmatch;

namespace {

struct Data {
  synth::Scene scene;
  EstimateInput input;
};

Data make(synth::SceneType type, double l1, double l2, double outliers, uint64_t seed, int n = 400,
          double noise_px = 0.5) {
  synth::SceneParams p;
  p.scene = type;
  p.lambda1 = l1;
  p.lambda2 = l2;
  p.noise_px = noise_px;
  p.outlier_fraction = outliers;
  p.n = n;
  p.seed = seed;
  Data d{synth::generate(p), {}};
  for (const DivisionCamera* c : {&d.scene.truth.cam1, &d.scene.truth.cam2}) {
    ImageInfo im;
    im.width = c->width;
    im.height = c->height;
    im.center = c->center;
    im.scale = c->scale;
    (c == &d.scene.truth.cam1 ? d.input.image1 : d.input.image2) = im;
  }
  for (const auto& m : d.scene.matches) {
    d.input.x1.push_back(m.x1);
    d.input.x2.push_back(m.x2);
  }
  return d;
}

// Options for one model kind and distortion mode, RANSAC seeded.
EstimateOptions options_for(ModelRequest model, DistortionMode mode, uint64_t seed) {
  EstimateOptions o;
  o.model = model;
  o.distortion = mode;
  o.ransac.seed = seed;
  return o;
}

struct Quality {
  double recall, precision;
};

Quality quality(const Data& d, const std::vector<int>& inliers) {
  int n_true = 0, hit = 0;
  for (const auto& m : d.scene.matches) n_true += m.inlier;
  for (int i : inliers) hit += d.scene.matches[i].inlier;
  return {static_cast<double>(hit) / n_true, inliers.empty() ? 0.0 : static_cast<double>(hit) / inliers.size()};
}

}  // namespace

TEST(EstimatePipeline, FundamentalWithSharedDistortion) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Data d = make(synth::SceneType::General, -0.3, -0.3, 0.5, seed);
    EstimateOptions o;
    o.model = ModelRequest::F;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& F = r.models.at(ModelKind::F);
    // One seed in three lands 0.014 off (a local minimum next to the truth): F pins λ down less
    // than H does. The benchmark's median over 50 seeds is the accuracy claim.
    EXPECT_NEAR(F.lambda1, -0.3, 0.02);
    EXPECT_EQ(F.lambda1, F.lambda2);
    const Quality q = quality(d, F.inlier_indices);
    EXPECT_GE(q.recall, 0.97);
    EXPECT_GE(q.precision, 0.97);
  }
}

TEST(EstimatePipeline, HomographyWithSeparateDistortion) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Data d = make(synth::SceneType::Plane, -0.2, -0.4, 0.5, seed);
    EstimateOptions o;
    o.model = ModelRequest::H;
    o.distortion = DistortionMode::Separate;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& H = r.models.at(ModelKind::H);
    EXPECT_NEAR(H.lambda1, -0.2, 0.01);
    EXPECT_NEAR(H.lambda2, -0.4, 0.01);
    const Quality q = quality(d, H.inlier_indices);
    EXPECT_GE(q.recall, 0.97);
    EXPECT_GE(q.precision, 0.97);
  }
}

// Every generator of every distortion family, with λ's off the sampled-λ grid {0, −0.15, −0.30}:
// a sampled-λ generator's hypotheses carry grid λ's only, so this holds only if the local
// optimisation frees λ (robust/two_view_estimator.h). F with separate λ's has a weakly determined
// direction (λ1 and λ2 trade against each other): both of its generators land in a wrong basin
// on some seeds (bench_estimate_synthetic: 8 and 4 of 40 more than 0.02 off), so one seed in six
// may miss there.
TEST(EstimatePipeline, EveryGeneratorRecoversAnOffGridLambda) {
  for (const SolverInfo& s : all_solvers()) {
    if (s.distortion == DistortionMode::None) continue;
    const bool f = s.kind == ModelKind::F;
    const bool separate = s.distortion == DistortionMode::Separate;
    const double l1 = separate ? -0.08 : -0.22, l2 = separate ? -0.37 : -0.22;
    const int seeds = f && separate ? 6 : 2;
    int within = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const Data d = make(f ? synth::SceneType::General : synth::SceneType::Plane, l1, l2, 0.5, seed);
      EstimateOptions o;
      o.model = f ? ModelRequest::F : ModelRequest::H;
      o.distortion = s.distortion;
      o.solver = s.name;
      o.ransac.seed = static_cast<uint64_t>(seed);
      const auto r = estimate_two_view(d.input, o);
      ASSERT_TRUE(r.found) << s.name << ": " << r.failure;
      const ModelEstimate& m = r.models.at(s.kind);
      EXPECT_EQ(m.solver, s.name);
      const double tolerance = f ? 0.02 : 0.01;
      within += std::abs(m.lambda1 - l1) <= tolerance && std::abs(m.lambda2 - l2) <= tolerance;
      const Quality q = quality(d, m.inlier_indices);
      EXPECT_GE(q.recall, 0.95) << s.name << " seed " << seed;
      EXPECT_GE(q.precision, 0.95) << s.name << " seed " << seed;
    }
    EXPECT_GE(within, f && separate ? seeds - 1 : seeds) << s.name;
  }
}

// A plausible range that excludes the whole sampled-λ grid (a known fisheye, --lambda-range
// -0.45,-0.35): the grid's λ's are clamped into it, so every draw still gives hypotheses;
// before, every hypothesis was implausible and no model was found. Also for E (e5_sampled_shared).
TEST(EstimatePipeline, LambdaRangeOffTheSampledGridStillFindsTheModel) {
  const LambdaGrid g = sampled_lambda_grid(-0.45, -0.35);
  ASSERT_EQ(g.size, 1);
  EXPECT_EQ(g.values[0], -0.35);
  EXPECT_EQ(sampled_lambda_grid(-2.0, 1.0).size, 3);
  for (const ModelRequest model : {ModelRequest::F, ModelRequest::H, ModelRequest::E}) {
    const bool h = model == ModelRequest::H;
    const Data d = make(h ? synth::SceneType::Plane : synth::SceneType::General, -0.4, -0.4, 0.3, 4);
    EstimateOptions o;
    o.model = model;
    o.lambda_range = {-0.45, -0.35};
    if (model == ModelRequest::E) {
      o.focal1_px = d.scene.truth.focal1_px;
      o.focal2_px = d.scene.truth.focal2_px;
    }
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& m = r.models.at(h ? ModelKind::H : ModelKind::F);
    EXPECT_NEAR(m.lambda1, -0.4, 0.02);
    EXPECT_GE(quality(d, m.inlier_indices).recall, 0.95);
  }
}

TEST(EstimatePipeline, PinholeBaselineLosesMostInliersUnderDistortion) {
  const Data d = make(synth::SceneType::Plane, -0.3, -0.3, 0.3, 5);
  EstimateOptions o;
  o.model = ModelRequest::H;
  o.ransac.seed = 5;
  const auto aware = estimate_two_view(d.input, o);
  o.distortion = DistortionMode::None;
  const auto pinhole = estimate_two_view(d.input, o);
  ASSERT_TRUE(aware.found);
  const double r_aware = quality(d, aware.models.at(ModelKind::H).inlier_indices).recall;
  const double r_pin = pinhole.found ? quality(d, pinhole.models.at(ModelKind::H).inlier_indices).recall : 0.0;
  EXPECT_GE(r_aware, 0.97);
  EXPECT_LT(r_pin, r_aware - 0.3);
}

TEST(EstimatePipeline, SeedScoreSelectsHForPlanesAndRotationsAndFForStructure) {
  for (auto type : {synth::SceneType::Plane, synth::SceneType::Rotation, synth::SceneType::General}) {
    const Data d = make(type, -0.25, -0.25, 0.3, 11);
    EstimateOptions o;
    o.model = ModelRequest::Auto;
    o.ransac.seed = 2;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    ASSERT_TRUE(r.seed_score.has_value());
    if (type == synth::SceneType::General) {
      EXPECT_LE(*r.seed_score, 0.5);
      EXPECT_EQ(r.selection.value().kind, ModelKind::F);
    } else {
      EXPECT_GE(*r.seed_score, 0.85) << synth::scene_name(type);
      EXPECT_EQ(r.selection.value().kind, ModelKind::H) << synth::scene_name(type);
    }
    EXPECT_FALSE(r.selection.value().reason.empty());
  }
}

TEST(EstimatePipeline, KernelVotingOnFewOutliers) {
  const Data d = make(synth::SceneType::Plane, -0.3, -0.3, 0.1, 3);
  EstimateOptions o;
  o.model = ModelRequest::H;
  o.lambda_selection = LambdaSelection::Voting;
  o.ransac.seed = 3;
  const auto r = estimate_two_view(d.input, o);
  ASSERT_TRUE(r.found) << r.failure;
  const ModelEstimate& H = r.models.at(ModelKind::H);
  EXPECT_NE(H.solver.find("voting"), std::string::npos);
  EXPECT_NEAR(H.lambda1, -0.3, 0.01);
  EXPECT_GE(quality(d, H.inlier_indices).recall, 0.97);
}

// The BIC distortion test: on undistorted data a free λ only fits the noise; for H the
// refined pinhole model is reported (λ = 0 exactly); F, whose λ's trade against the matrix,
// may keep a λ but only a tiny one. A real distortion, even a mild one, is always kept.
// A λ the data do not determine must buy a tenth of the pinhole cost to be kept: on few
// matches of an undistorted scene (40, a third of them wrong) the distortion families fit
// noise and outliers with λ; the pinhole model must be reported whenever the gain is smaller.
TEST(EstimatePipeline, UndeterminedLambdaMustBuyATenthOfThePinholeCost) {
  int undetermined = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    for (auto type : {synth::SceneType::General, synth::SceneType::Plane}) {
      EstimateOptions o;
      o.model = type == synth::SceneType::General ? ModelRequest::F : ModelRequest::H;
      o.ransac.seed = seed;
      const auto r = estimate_two_view(make(type, 0.0, 0.0, 0.33, seed, 40).input, o);
      if (!r.found) continue;
      const ModelEstimate& m = r.models.begin()->second;
      if (!m.distortion_test || m.lambda_certainty.determined) continue;
      ++undetermined;
      const DistortionTest& t = *m.distortion_test;
      EXPECT_GE(t.penalty, 0.1 * t.pinhole_cost - 1e-9) << "seed " << seed;
      EXPECT_EQ(t.distortion_kept, t.pinhole_cost - t.distortion_cost > t.penalty);
      if (!t.distortion_kept) {
        EXPECT_EQ(m.lambda1, 0.0);
      }
    }
  }
  EXPECT_GE(undetermined, 3);  // the rule was exercised
}

TEST(EstimatePipeline, DistortionTestKeepsLambdaOnlyWhenItPaysForItself) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    for (auto type : {synth::SceneType::General, synth::SceneType::Plane}) {
      const bool is_f = type == synth::SceneType::General;
      const char* name = is_f ? "F" : "H";
      const ModelKind kind = is_f ? ModelKind::F : ModelKind::H;
      EstimateOptions o;
      o.model = is_f ? ModelRequest::F : ModelRequest::H;
      o.ransac.seed = seed;
      o.distortion = DistortionMode::Separate;
      const auto clean = estimate_two_view(make(type, 0.0, 0.0, 0.3, seed).input, o);
      ASSERT_TRUE(clean.found) << clean.failure;
      const ModelEstimate& c = clean.models.at(kind);
      ASSERT_TRUE(c.distortion_test.has_value());
      const DistortionTest& ct = *c.distortion_test;
      EXPECT_EQ(ct.distortion_kept, ct.pinhole_cost - ct.distortion_cost > ct.penalty);
      if (!is_f) {
        EXPECT_FALSE(ct.distortion_kept) << "seed " << seed;
      }
      if (!ct.distortion_kept) {
        EXPECT_EQ(c.lambda1, 0.0);
        EXPECT_EQ(c.lambda2, 0.0);
      }
      EXPECT_LE(std::abs(c.lambda1), 0.01) << name << " seed " << seed;
      EXPECT_LE(std::abs(c.lambda2), 0.01) << name << " seed " << seed;

      const auto mild = estimate_two_view(make(type, -0.05, -0.1, 0.3, seed).input, o);
      ASSERT_TRUE(mild.found) << mild.failure;
      const ModelEstimate& m = mild.models.at(kind);
      ASSERT_TRUE(m.distortion_test.has_value());
      EXPECT_TRUE(m.distortion_test->distortion_kept) << name << " seed " << seed;
      // The pinhole model costs more than twice as much: not a close call.
      EXPECT_GT(m.distortion_test->pinhole_cost, 2 * m.distortion_test->distortion_cost) << name << " seed " << seed;
      const double tol = is_f ? 0.07 : 0.01;  // separate λ's are weakly determined by F
      EXPECT_NEAR(m.lambda1, -0.05, tol) << name << " seed " << seed;
      EXPECT_NEAR(m.lambda2, -0.1, tol) << name << " seed " << seed;
    }
  }
}

// λ comes with its standard deviation; on a general scene with λ −0.3 it is determined, small,
// and the truth lies within a few σ of the estimate.
TEST(EstimatePipeline, LambdaSigmaIsSmallAndHonestWhereTheDataFixLambda) {
  int within = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const Data d = make(synth::SceneType::General, -0.3, -0.3, 0.3, seed);
    EstimateOptions o;
    o.model = ModelRequest::F;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& F = r.models.at(ModelKind::F);
    ASSERT_TRUE(F.lambda_certainty.sigma.has_value());
    EXPECT_TRUE(F.lambda_certainty.determined) << F.lambda_certainty.reason;
    const double s = F.lambda_certainty.sigma->x();
    EXPECT_GT(s, 0.0);
    EXPECT_LT(s, 0.02);
    within += std::abs(F.lambda1 + 0.3) <= 3.0 * s;
  }
  EXPECT_GE(within, 5);  // a 3σ interval misses rarely
}

// A camera that did not move (x2 = x1 up to noise, both images through λ −0.3): H = I fits
// every λ equally, so λ is not determined — and says so — instead of a confident number.
TEST(EstimatePipeline, NearStaticPairDoesNotDetermineLambda) {
  int undetermined = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Data d = make(synth::SceneType::Plane, -0.3, -0.3, 0.0, seed);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.3);
    for (size_t i = 0; i < d.input.x1.size(); ++i)
      d.input.x2[i] = d.input.x1[i] + Eigen::Vector2d(0.2 + noise(rng), -0.1 + noise(rng));
    EstimateOptions o;
    o.model = ModelRequest::H;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& H = r.models.at(ModelKind::H);
    undetermined += !H.lambda_certainty.determined;
    if (!H.lambda_certainty.determined) {
      EXPECT_FALSE(H.lambda_certainty.reason.empty());
    }
  }
  EXPECT_EQ(undetermined, 5);
}

// A static background (the camera barely moved: H ≈ I, λ not determined) with a planar object
// that moved in front of it, both through λ −0.3: the object's H among the correspondences the
// background leaves (TwoViewEstimate::second_motion) determines the lens's λ; the background's
// own model still says it cannot tell.
TEST(EstimatePipeline, SecondMotionDeterminesLambdaBehindAStaticBackground) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Data d = make(synth::SceneType::Static, -0.3, -0.3, 0.2, seed, 300);
    const Data object = make(synth::SceneType::Plane, -0.3, -0.3, 0.0, seed + 100, 120);
    const int first_object = static_cast<int>(d.input.x1.size());
    d.input.x1.insert(d.input.x1.end(), object.input.x1.begin(), object.input.x1.end());
    d.input.x2.insert(d.input.x2.end(), object.input.x2.begin(), object.input.x2.end());
    EstimateOptions o;
    o.ransac.seed = seed;
    // One camera's two frames: its centre is the same in both (without it, each image's own
    // centre part leaves the object's H, 120 points on a patch, not determined).
    o.same_camera = true;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate* reported = r.reported_model();
    ASSERT_NE(reported, nullptr);
    EXPECT_FALSE(reported->lambda_certainty.determined) << "seed " << seed;
    ASSERT_TRUE(r.second_motion.has_value()) << "seed " << seed;
    ASSERT_TRUE(r.second_motion->model.has_value()) << "seed " << seed << ": " << r.second_motion->failure;
    const ModelEstimate& h = *r.second_motion->model;
    int on_object = 0;
    for (const int i : h.inlier_indices) on_object += i >= first_object;
    EXPECT_GE(on_object, 110) << "seed " << seed;
    EXPECT_GE(on_object, 0.95 * h.inliers) << "seed " << seed;
    EXPECT_TRUE(h.lambda_certainty.determined) << "seed " << seed << ": " << h.lambda_certainty.reason;
    const auto lens = r.lens_lambda();
    ASSERT_TRUE(lens.has_value()) << "seed " << seed;
    EXPECT_EQ(lens->source, "second_motion");
    EXPECT_NEAR(lens->lambda.x(), -0.3, 0.02) << "seed " << seed;
    EXPECT_NEAR(lens->lambda.x(), -0.3, 3.0 * lens->sigma.x() + 0.002) << "seed " << seed;
  }
}

// Without a second motion (the static background and random mismatches only), what the search
// finds among the leftovers is a chance fit: the lens's λ stays "cannot tell".
TEST(EstimatePipeline, NoSecondMotionAmongMismatchesLeavesLambdaUndetermined) {
  int searched = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const Data d = make(synth::SceneType::Static, -0.3, -0.3, 0.3, seed, 400);
    EstimateOptions o;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    searched += r.second_motion.has_value();
    EXPECT_FALSE(r.lens_lambda().has_value()) << "seed " << seed << ": " << r.lens_lambda()->source;
  }
  EXPECT_GE(searched, 6);
}

// The distortion family contains the pinhole model, and its refinement also starts from the
// refined pinhole optimum: its final cost is never above the pinhole model's.
TEST(EstimatePipeline, DistortionRefinementNeverEndsAbovePinhole) {
  int compared = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    for (auto type : {synth::SceneType::General, synth::SceneType::Plane}) {
      const Data d = make(type, seed % 3 == 0 ? 0.0 : -0.05, -0.05, 0.4, seed, 200);
      EstimateOptions o;
      o.model = type == synth::SceneType::General ? ModelRequest::F : ModelRequest::H;
      o.ransac.seed = seed;
      const auto r = estimate_two_view(d.input, o);
      if (!r.found) continue;
      const ModelEstimate& m = r.models.begin()->second;
      if (!m.distortion_test) continue;
      ++compared;
      EXPECT_LE(m.distortion_test->distortion_cost, m.distortion_test->pinhole_cost + 1e-9) << "seed " << seed;
    }
  }
  EXPECT_GE(compared, 20);
}

// Separate λ's must be worth their extra parameter: one lens (λ1 = λ2) asked for separately
// comes back shared, two different lenses stay separate.
TEST(EstimatePipeline, SeparateLambdasOnlyWhenTheyPayForThemselves) {
  int shared_kept = 0, separate_kept = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const EstimateOptions o = options_for(ModelRequest::H, DistortionMode::Separate, seed);
    const auto one = estimate_two_view(make(synth::SceneType::Plane, -0.2, -0.2, 0.3, seed).input, o);
    ASSERT_TRUE(one.found) << one.failure;
    const ModelEstimate& a = one.models.at(ModelKind::H);
    ASSERT_TRUE(a.separate_test.has_value());
    // One lens: λ1 − λ2 is within a few σ of 0, so the shared model is refitted and compared.
    ASSERT_TRUE(a.separate_test->lambda_difference_sigmas.has_value());
    EXPECT_LT(*a.separate_test->lambda_difference_sigmas, 20.0);
    EXPECT_TRUE(std::isfinite(a.separate_test->pinhole_cost));
    EXPECT_EQ(a.separate_test->distortion_kept,
              a.separate_test->pinhole_cost - a.separate_test->distortion_cost > a.separate_test->penalty);
    if (!a.separate_test->distortion_kept) {
      ++shared_kept;
      EXPECT_EQ(a.lambda1, a.lambda2);
      EXPECT_NEAR(a.lambda1, -0.2, 0.02);
    }
    const auto two = estimate_two_view(make(synth::SceneType::Plane, -0.1, -0.4, 0.3, seed).input, o);
    ASSERT_TRUE(two.found) << two.failure;
    const ModelEstimate& b = two.models.at(ModelKind::H);
    ASSERT_TRUE(b.separate_test.has_value());
    separate_kept += b.separate_test->distortion_kept;
    // Two lenses 0.3 apart: far beyond 20 σ of the difference, kept with no shared refit.
    ASSERT_TRUE(b.separate_test->lambda_difference_sigmas.has_value());
    EXPECT_GE(*b.separate_test->lambda_difference_sigmas, 20.0);
    EXPECT_TRUE(std::isnan(b.separate_test->pinhole_cost));
    EXPECT_NEAR(b.lambda1, -0.1, 0.03);
    EXPECT_NEAR(b.lambda2, -0.4, 0.03);
  }
  EXPECT_GE(shared_kept, 3);
  EXPECT_EQ(separate_kept, 4);
}

// One λ asked for two different lenses (images of one size get a shared λ by default): the
// compromise it finds is no measurement of either, and the report says so and why; one lens
// seen twice keeps its determined λ. (Planes: a shared F over two lenses can also settle in a
// basin where both refit alike — a general scene at −0.16 / −0.24 gave −1.18 — which no refit
// from it reveals. Which check refuses first depends on the basin the search ends in: the
// halves can disagree before the separate refit is tried, so most refusals, not all, name it.)
TEST(EstimatePipeline, SharedLambdaOverTwoLensesIsNotDetermined) {
  int named = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const EstimateOptions o = options_for(ModelRequest::H, DistortionMode::Shared, seed);
    const auto two = estimate_two_view(make(synth::SceneType::Plane, -0.16, -0.24, 0.3, seed).input, o);
    ASSERT_TRUE(two.found) << two.failure;
    const LambdaCertainty& c2 = two.models.at(ModelKind::H).lambda_certainty;
    EXPECT_FALSE(c2.determined) << "seed " << seed;
    // Since issue 37 the compromise's σ (each image's centre, the misfit of one λ for two
    // lenses) often refuses it before the separate refit is tried.
    named += c2.reason.find("distortions differ") != std::string::npos || c2.reason.find("sigma(lambda)") != std::string::npos;
    const auto one = estimate_two_view(make(synth::SceneType::Plane, -0.2, -0.2, 0.3, seed).input, o);
    ASSERT_TRUE(one.found) << one.failure;
    const LambdaCertainty& c1 = one.models.at(ModelKind::H).lambda_certainty;
    EXPECT_TRUE(c1.determined) << "seed " << seed << ": " << c1.reason;
  }
  EXPECT_GE(named, 8);
}

// A model that RANSAC was unlikely ever to sample from clean data (20 of 200 correspondences
// right: 10,000 samples of 5 held an outlier-free one with probability 0.1) may be a chance
// fit: whatever its covariance says, its λ is not determined. With 60 % inliers it is.
TEST(EstimatePipeline, ChanceFitDoesNotDetermineLambda) {
  int found = 0, determined = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    EstimateOptions o;
    o.model = ModelRequest::H;
    o.ransac.seed = seed;
    const auto few = estimate_two_view(make(synth::SceneType::Plane, -0.3, -0.3, 0.9, seed, 200).input, o);
    if (few.found) {
      ++found;
      EXPECT_FALSE(few.models.at(ModelKind::H).lambda_certainty.determined) << "seed " << seed;
    }
    if (seed > 4) continue;
    const auto many = estimate_two_view(make(synth::SceneType::Plane, -0.3, -0.3, 0.4, seed, 200).input, o);
    ASSERT_TRUE(many.found) << many.failure;
    determined += many.models.at(ModelKind::H).lambda_certainty.determined;
  }
  EXPECT_GE(found, 1);
  EXPECT_EQ(determined, 4);
}

// Where RANSAC may have found a chance fit, the distortion test has no sound pinhole model to
// protect: λ is weighed by BIC alone, not by the tenth of the pinhole cost that an undetermined
// λ must otherwise buy. With 85 % outliers (30 inliers of a plane at λ −0.3) and a search cut
// to 1000 samples (a clean one among them with probability 0.40), the distortion model is kept
// where BIC says so, and those models find the plane: more than half of its inliers, λ within
// 0.05. (Under the tenth, one of the five found here reverted to the pinhole model.)
TEST(EstimatePipeline, ChanceFitComparesTheModelsByBicAlone) {
  int chance = 0, kept_on_plane = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    EstimateOptions o = options_for(ModelRequest::H, DistortionMode::Shared, seed);
    o.ransac.max_iterations = 1000;
    const Data d = make(synth::SceneType::Plane, -0.3, -0.3, 0.85, seed, 200);
    const auto r = estimate_two_view(d.input, o);
    if (!r.found) continue;
    const ModelEstimate& m = r.models.at(ModelKind::H);
    if (!m.distortion_test || m.lambda_certainty.determined) continue;
    const DistortionTest& t = *m.distortion_test;
    if (t.penalty >= 0.1 * t.pinhole_cost) continue;  // neither model a possible chance fit
    ++chance;
    EXPECT_EQ(t.distortion_kept, t.pinhole_cost - t.distortion_cost > t.penalty);
    if (t.distortion_kept && std::abs(m.lambda1 + 0.3) < 0.05 && quality(d, m.inlier_indices).recall > 0.5)
      ++kept_on_plane;
  }
  EXPECT_GE(chance, 2);
  EXPECT_GE(kept_on_plane, 2);
}

// An H's λ that its inliers fix (σ small, far from 0) but a cross-check doubts is weighed by
// BIC alone: the guard of a tenth of the pinhole cost is for fitted noise. A plane at λ −0.1
// seen only right of the centre (300 matches; the halves cannot be compared) among 1200
// outliers, whose cost the guard scales with: the distortion model stays, its λ near the truth
// and "not determined". (Under the guard 3 of the 4 seeds fell back to the pinhole model, with
// 189-235 of the 300 inliers.)
TEST(EstimatePipeline, SignificantHLambdaThatACrossCheckDoubtsIsNotRevertedToPinhole) {
  int checked = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Data all = make(synth::SceneType::Plane, -0.1, -0.1, 0.0, seed, 900);
    EstimateInput in = all.input;
    in.x1.clear();
    in.x2.clear();
    for (const auto& m : all.scene.matches)
      if (m.x1.x() > all.input.image1.center.x() + 40.0 && in.x1.size() < 300) {
        in.x1.push_back(m.x1);
        in.x2.push_back(m.x2);
      }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ux(0.0, in.image1.width - 1.0), uy(0.0, in.image1.height - 1.0);
    while (in.x1.size() < 1500) {  // outliers over the whole image
      in.x1.emplace_back(ux(rng), uy(rng));
      in.x2.emplace_back(ux(rng), uy(rng));
    }
    EstimateOptions o = options_for(ModelRequest::H, DistortionMode::Shared, seed);
    const auto r = estimate_two_view(in, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& m = r.models.at(ModelKind::H);
    ASSERT_TRUE(m.distortion_test);
    const DistortionTest& t = *m.distortion_test;
    EXPECT_FALSE(m.lambda_certainty.determined);
    EXPECT_NE(m.lambda_certainty.reason.find("one side"), std::string::npos) << m.lambda_certainty.reason;
    EXPECT_TRUE(t.distortion_kept) << "seed " << seed;
    EXPECT_NEAR(m.lambda1, -0.1, 0.02) << "seed " << seed;
    EXPECT_GE(m.inliers, 295) << "seed " << seed;
    checked += t.pinhole_cost - t.distortion_cost < 0.1 * t.pinhole_cost;  // the guard would bind
  }
  EXPECT_GE(checked, 2);
}

// In a 3D scene the H found among F's inliers is a near-planar part of it and may bend λ to
// absorb the parallax: when it disagrees with F's λ by more than 3σ (and 0.02) it is flagged,
// and F's λ, which sees the whole scene, stays determined. (Since the rank-2 manifold and the
// inner LO samples the H's of these scenes mostly agree with F, 0.0005–0.017 apart; the rule
// itself is tested on its own below.)
TEST(EstimatePipeline, HThatDisagreesWithFInA3DSceneLosesItsLambda) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    EstimateOptions o;
    o.model = ModelRequest::Auto;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(make(synth::SceneType::General, -0.3, -0.3, 0.2, seed).input, o);
    ASSERT_TRUE(r.found) << r.failure;
    ASSERT_TRUE(r.selection && r.selection->kind == ModelKind::F);
    const ModelEstimate& F = r.models.at(ModelKind::F);
    EXPECT_TRUE(F.lambda_certainty.determined) << F.lambda_certainty.reason;
    const ModelEstimate* H = r.model(ModelKind::H);
    if (!H || !H->lambda_certainty.sigma || !F.lambda_certainty.sigma) continue;
    const double diff = std::abs(H->lambda_certainty.fitted->x() - F.lambda_certainty.fitted->x());
    const double sd = std::hypot(H->lambda_certainty.sigma->x(), F.lambda_certainty.sigma->x());
    // The rule: more than 3σ of the difference and more than max_lambda_sigma apart.
    if (diff > 3.0 * sd && diff > o.max_lambda_sigma) {
      EXPECT_FALSE(H->lambda_certainty.determined);
      EXPECT_FALSE(H->lambda_certainty.reason.empty());
    }
  }
}

// The agreement rule on its own: F at −0.30 ± 0.004, H at −0.36 or −0.33 ± 0.005 (9.4σ or 4.7σ).
// Below seed score 0.5 only H is doubted, from 0.5 to the cutoff both, at the cutoff F — and H
// too here, being more than 0.05 from F; 0.01 apart (under 0.02) doubts neither.
TEST(EstimatePipeline, LambdaAgreementDoubtsWhomTheSeedScoreSays) {
  auto model = [](double lambda, double sigma) {
    ModelEstimate m;
    m.lambda1 = m.lambda2 = lambda;
    m.lambda_certainty.sigma = m.lambda_certainty.sigma_fit = Eigen::Vector2d(sigma, sigma);
    m.lambda_certainty.fitted = Eigen::Vector2d(lambda, lambda);
    return m;
  };
  struct Case {
    double h_lambda, seed_score;
    bool f_doubted, h_doubted;
  };
  for (const Case c : {Case{-0.36, 0.3, false, true}, Case{-0.36, 0.7, true, true}, Case{-0.36, 0.9, true, true},
                       Case{-0.33, 0.9, true, false}, Case{-0.31, 0.3, false, false}, Case{-0.31, 0.7, false, false}}) {
    ModelEstimate f = model(-0.30, 0.004), h = model(c.h_lambda, 0.005);
    check_lambda_agreement(f, h, c.seed_score, 0.8, 0.02);
    EXPECT_EQ(!f.lambda_certainty.determined, c.f_doubted) << c.h_lambda << " at " << c.seed_score;
    EXPECT_EQ(!h.lambda_certainty.determined, c.h_doubted) << c.h_lambda << " at " << c.seed_score;
    EXPECT_EQ(f.lambda_certainty.reason.empty(), !c.f_doubted);
  }
}

// An F whose λ its own checks already refused is no evidence against the H's between seed
// score 0.5 and the cutoff; below 0.5 (a near-planar part of a 3D scene) and at the cutoff
// (F degenerate, but more than 0.05 away) it still is.
TEST(EstimatePipeline, RefusedFLambdaDoesNotRefuteHBetweenDominantPlaneAndCutoff) {
  auto model = [](double lambda, double sigma, bool determined) {
    ModelEstimate m;
    m.lambda1 = m.lambda2 = lambda;
    m.lambda_certainty.sigma = m.lambda_certainty.sigma_fit = Eigen::Vector2d(sigma, sigma);
    m.lambda_certainty.fitted = Eigen::Vector2d(lambda, lambda);
    m.lambda_certainty.determined = determined;
    if (!determined) m.lambda_certainty.reason = "the halves disagree";
    return m;
  };
  struct Case {
    double seed_score;
    bool f_determined, h_doubted;
  };
  for (const Case c : {Case{0.6, false, false}, Case{0.75, false, false}, Case{0.6, true, true},
                       Case{0.3, false, true}, Case{0.9, false, true}}) {
    ModelEstimate f = model(-0.32, 0.033, c.f_determined), h = model(-0.13, 0.011, true);
    check_lambda_agreement(f, h, c.seed_score, 0.8, 0.02);
    EXPECT_EQ(!h.lambda_certainty.determined, c.h_doubted) << c.seed_score << " F determined " << c.f_determined;
    EXPECT_FALSE(f.lambda_certainty.determined);
    if (!c.f_determined) {
      EXPECT_EQ(f.lambda_certainty.reason, "the halves disagree");
    }
  }
}

// A fan — many points of image 1 matched to one point of image 2, as a repetitive pattern
// gives a ratio test — is explained by any F whose epipole is there: such a model's λ is not
// determined, however small its σ.
TEST(EstimatePipeline, FanOfMatchesOntoOnePointDoesNotDetermineLambda) {
  int fans = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Data d = make(synth::SceneType::General, -0.3, -0.3, 0.0, seed, 60);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 999.0);
    for (int k = 0; k < 140; ++k) {
      d.input.x1.push_back(Eigen::Vector2d(u(rng), u(rng)));
      d.input.x2.push_back(Eigen::Vector2d(700.0, 300.0) + 0.2 * Eigen::Vector2d(u(rng), u(rng)) / 999.0);
    }
    EstimateOptions o;
    o.model = ModelRequest::F;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& F = r.models.at(ModelKind::F);
    int fan = 0;
    for (int i : F.inlier_indices) fan += i >= 60;
    if (fan > 0.2 * F.inliers) {
      ++fans;
      EXPECT_FALSE(F.lambda_certainty.determined) << "seed " << seed;
    }
    // The 60 true correspondences alone do determine λ.
    Data clean = make(synth::SceneType::General, -0.3, -0.3, 0.0, seed, 60);
    const auto c = estimate_two_view(clean.input, o);
    ASSERT_TRUE(c.found);
    EXPECT_TRUE(c.models.at(ModelKind::F).lambda_certainty.determined) << c.models.at(ModelKind::F).lambda_certainty.reason;
  }
  EXPECT_EQ(fans, 3);  // the fan is all inliers of some F: RANSAC takes it
}

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}
double rotation_error_deg(const Eigen::Matrix3d& R, const Eigen::Matrix3d& truth) {
  return std::acos(std::clamp(0.5 * ((R * truth.transpose()).trace() - 1.0), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

// The E family (--focal) on calibrated scenes: λ = −0.2, 30–50 % outliers, σ 0.5 px.
TEST(EstimatePipeline, EssentialWithSharedDistortion) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const double outliers = seed % 2 ? 0.3 : 0.5;
    const Data d = make(synth::SceneType::General, -0.2, -0.2, outliers, seed);
    EstimateOptions o;
    o.model = ModelRequest::E;
    o.focal1_px = d.scene.truth.focal1_px;
    o.focal2_px = d.scene.truth.focal2_px;
    o.ransac.seed = seed;
    const auto r = estimate_two_view(d.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    ASSERT_TRUE(r.focal_px);
    EXPECT_STREQ(r.kind_name(ModelKind::F), "E");
    const ModelEstimate& E = r.models.at(ModelKind::F);
    ASSERT_TRUE(E.essential);
    EXPECT_EQ(E.solver, "e5_sampled_shared");
    EXPECT_NEAR(E.lambda1, -0.2, 0.01) << "seed " << seed;
    ASSERT_TRUE(E.lambda_certainty.sigma);
    EXPECT_TRUE(E.lambda_certainty.determined) << E.lambda_certainty.reason;
    EXPECT_LT(rotation_error_deg(E.essential->R, d.scene.truth.R), 0.5) << "seed " << seed;
    EXPECT_LT(angle_deg(E.essential->t, d.scene.truth.t), 2.0) << "seed " << seed;
    EXPECT_GE(quality(d, E.inlier_indices).recall, 0.95) << "seed " << seed;
    // E is [t]×R, and F = K2⁻ᵀ E K1⁻¹ up to scale.
    const double f1 = *o.focal1_px / d.input.image1.scale, f2 = *o.focal2_px / d.input.image2.scale;
    Eigen::Matrix3d F = Eigen::Vector3d(1 / f2, 1 / f2, 1).asDiagonal() * E.essential->E *
                        Eigen::Vector3d(1 / f1, 1 / f1, 1).asDiagonal();
    F /= F.norm();
    if (F.cwiseProduct(E.matrix).sum() < 0) F = -F;
    EXPECT_LT((F - E.matrix).norm(), 1e-9);
  }
}

TEST(EstimatePipeline, EssentialOptionsAndAuto) {
  EstimateOptions o;
  o.model = ModelRequest::E;
  EXPECT_THROW(o.check(), OptionError);
  o.focal1_px = 1000.0;
  EXPECT_THROW(o.check(), OptionError);  // both or neither
  o.focal2_px = -1.0;
  EXPECT_THROW(o.check(), OptionError);
  o.focal2_px = 1000.0;
  EXPECT_NO_THROW(o.check());
  // auto with focal lengths: E and H, E selected on a general scene.
  const Data d = make(synth::SceneType::General, -0.2, -0.2, 0.4, 7);
  o.model = ModelRequest::Auto;
  o.focal1_px = d.scene.truth.focal1_px;
  o.focal2_px = d.scene.truth.focal2_px;
  o.ransac.seed = 7;
  const auto r = estimate_two_view(d.input, o);
  ASSERT_TRUE(r.found) << r.failure;
  ASSERT_TRUE(r.selection);
  EXPECT_EQ(r.selection->kind, ModelKind::F);
  EXPECT_STREQ(r.kind_name(r.selection->kind), "E");
  ASSERT_TRUE(r.models.at(ModelKind::F).essential);
  // A plane: H selected by the seed score on E's inliers.
  const Data plane = make(synth::SceneType::Plane, -0.2, -0.2, 0.3, 7);
  o.focal1_px = plane.scene.truth.focal1_px;
  o.focal2_px = plane.scene.truth.focal2_px;
  const auto rp = estimate_two_view(plane.input, o);
  ASSERT_TRUE(rp.found) << rp.failure;
  ASSERT_TRUE(rp.selection);
  EXPECT_EQ(rp.selection->kind, ModelKind::H) << rp.selection->reason;
}

// E against F on the same scenes: accuracy and time per estimate (printed; the README's numbers).
TEST(EstimatePipeline, EssentialAgainstFundamental) {
  const int seeds = 10;
  double ms[2] = {0, 0}, lam[2] = {0, 0}, rot_max = 0, tdir_max = 0, recall_min[2] = {1, 1};
  for (uint64_t seed = 1; seed <= seeds; ++seed) {
    const Data d = make(synth::SceneType::General, -0.2, -0.2, seed % 2 ? 0.3 : 0.5, 100 + seed);
    for (int e = 0; e < 2; ++e) {
      EstimateOptions o;
      o.model = e ? ModelRequest::E : ModelRequest::F;
      if (e) {
        o.focal1_px = d.scene.truth.focal1_px;
        o.focal2_px = d.scene.truth.focal2_px;
      }
      o.ransac.seed = seed;
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = estimate_two_view(d.input, o);
      ms[e] += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / seeds;
      ASSERT_TRUE(r.found) << r.failure;
      const ModelEstimate& m = r.models.at(ModelKind::F);
      lam[e] = std::max(lam[e], std::abs(m.lambda1 + 0.2));
      recall_min[e] = std::min(recall_min[e], quality(d, m.inlier_indices).recall);
      if (e) {
        rot_max = std::max(rot_max, rotation_error_deg(m.essential->R, d.scene.truth.R));
        tdir_max = std::max(tdir_max, angle_deg(m.essential->t, d.scene.truth.t));
      }
    }
  }
  std::printf("F: %.1f ms per estimate, max |dlambda| %.4f, min recall %.3f\n", ms[0], lam[0], recall_min[0]);
  std::printf("E: %.1f ms per estimate, max |dlambda| %.4f, min recall %.3f, max rotation error %.3f deg, max "
              "translation direction error %.3f deg\n",
              ms[1], lam[1], recall_min[1], rot_max, tdir_max);
  EXPECT_LT(lam[1], 0.01);
  EXPECT_LT(rot_max, 0.5);
  EXPECT_LT(tdir_max, 2.0);
  EXPECT_GE(recall_min[1], 0.95);
}

// `--solver e6l`: the E family's hypotheses from the 6-point minimal E + λ solver (6-point
// samples) give the same pose and λ as the default generator; it needs the focal lengths
// and one shared λ.
TEST(EstimatePipeline, SixPointEssentialSolverOnRequest) {
  const Data d = make(synth::SceneType::General, -0.3, -0.3, 0.5, 211);
  EstimateOptions o;
  o.model = ModelRequest::E;
  o.focal1_px = d.scene.truth.focal1_px;
  o.focal2_px = d.scene.truth.focal2_px;
  o.solver = kE6lSolver;
  o.ransac.seed = 3;
  const auto r = estimate_two_view(d.input, o);
  ASSERT_TRUE(r.found) << r.failure;
  const ModelEstimate& m = r.models.at(ModelKind::F);
  EXPECT_EQ(m.solver, "e6l");
  EXPECT_LT(std::abs(m.lambda1 + 0.3), 0.01);
  ASSERT_TRUE(m.essential.has_value());
  EXPECT_LT(rotation_error_deg(m.essential->R, d.scene.truth.R), 0.5);
  EXPECT_LT(angle_deg(m.essential->t, d.scene.truth.t), 2.0);
  EXPECT_GE(quality(d, m.inlier_indices).recall, 0.95);

  EstimateOptions no_focal;
  no_focal.solver = kE6lSolver;
  EXPECT_THROW(no_focal.check(), OptionError);
  EstimateOptions separate = o;
  separate.distortion = DistortionMode::Separate;
  EXPECT_THROW(separate.check(), OptionError);
}

// At or above the seed-score cutoff an H explains F's (or E's) inliers: F is degenerate and
// its λ is not a measurement, in auto and FH as in E alone (which estimates the H only to
// check λ, and does not report it). A general scene stays determined.
TEST(EstimatePipeline, DegenerateFOrELambdaIsNotDetermined) {
  const Data plane = make(synth::SceneType::Plane, -0.3, -0.3, 0.5, 31);
  for (const ModelRequest request : {ModelRequest::FH, ModelRequest::E}) {
    EstimateOptions o;
    o.model = request;
    if (request == ModelRequest::E) {
      o.focal1_px = plane.scene.truth.focal1_px;
      o.focal2_px = plane.scene.truth.focal2_px;
    }
    o.ransac.seed = 5;
    const auto r = estimate_two_view(plane.input, o);
    ASSERT_TRUE(r.found) << r.failure;
    const ModelEstimate& f = r.models.at(ModelKind::F);
    EXPECT_FALSE(f.lambda_certainty.determined);
    // Degenerate, or (since issue 37, each image's centre a nuisance) its σ refuses it first.
    EXPECT_TRUE(f.lambda_certainty.reason.find("degenerate") != std::string::npos ||
                f.lambda_certainty.reason.find("sigma(lambda)") != std::string::npos)
        << f.lambda_certainty.reason;
    EXPECT_EQ(r.models.count(ModelKind::H), request == ModelRequest::FH ? 1u : 0u);
  }
  const Data general = make(synth::SceneType::General, -0.3, -0.3, 0.5, 32);
  EstimateOptions o;
  o.model = ModelRequest::E;
  o.focal1_px = general.scene.truth.focal1_px;
  o.focal2_px = general.scene.truth.focal2_px;
  const auto r = estimate_two_view(general.input, o);
  ASSERT_TRUE(r.found) << r.failure;
  EXPECT_TRUE(r.models.at(ModelKind::F).lambda_certainty.determined) << r.models.at(ModelKind::F).lambda_certainty.reason;
}

// A shared λ's σ includes its dependence on the distortion centre (EstimateOptions::
// center_sigma): for one camera (same_camera), moving both images' centre by center_sigma
// along x and along y changes the estimated λ by what sigma_center says (noise-free
// correspondences on a patch right of the centre, as a chessboard held there, so that the
// change is the centre's alone). Each image's centre on its own: test_stereo_rig_sigma.cpp.
TEST(EstimatePipeline, LambdaSigmaIncludesTheDistortionCentre) {
  int compared = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Data d = make(synth::SceneType::Plane, -0.4, -0.4, 0.0, seed, 2000, 0.0);
    EstimateOptions o = options_for(ModelRequest::H, DistortionMode::Shared, seed);
    o.same_camera = true;
    o.misfit_sigma = false;  // the centre's part alone
    EstimateInput patch = d.input;
    patch.x1.clear();
    patch.x2.clear();
    for (size_t i = 0; i < d.input.x1.size(); ++i)
      if (const Eigen::Vector2d x = (d.input.x1[i] - d.input.image1.center) / d.input.image1.scale;
          x.x() > 0.3 && x.x() < 0.8 && std::abs(x.y()) < 0.3) {
        patch.x1.push_back(d.input.x1[i]);
        patch.x2.push_back(d.input.x2[i]);
      }
    ASSERT_GE(patch.x1.size(), 60u);
    const auto base = estimate_two_view(patch, o);
    ASSERT_TRUE(base.found) << base.failure;
    const ModelEstimate& h = base.models.at(ModelKind::H);
    const LambdaCertainty& c = h.lambda_certainty;
    ASSERT_TRUE(c.sigma && c.sigma_center && c.sigma_fit);
    EXPECT_NEAR(c.sigma->x(), std::hypot(c.sigma_fit->x(), c.sigma_center->x()), 1e-12);
    EXPECT_FALSE(c.sigma_center_images.has_value());
    double moved2 = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      EstimateInput shifted = patch;  // the centre moved by +shift: every pixel by −shift
      for (auto* xs : {&shifted.x1, &shifted.x2})
        for (Eigen::Vector2d& x : *xs) x[axis] -= o.center_sigma * patch.image1.scale;
      const auto r = estimate_two_view(shifted, o);
      ASSERT_TRUE(r.found) << r.failure;
      moved2 += std::pow(r.models.at(ModelKind::H).lambda1 - h.lambda1, 2);
    }
    EXPECT_NEAR(std::sqrt(moved2), c.sigma_center->x(), 0.15 * c.sigma_center->x()) << "seed " << seed;
    ++compared;
    // A centre known exactly: no centre part.
    EstimateOptions known = o;
    known.center_sigma = 0.0;
    const auto k = estimate_two_view(patch, known);
    ASSERT_TRUE(k.found) << k.failure;
    EXPECT_FALSE(k.models.at(ModelKind::H).lambda_certainty.sigma_center.has_value());
  }
  EXPECT_EQ(compared, 4);
}

// RefinementOptions::influence_limit_sigmas: the inliers left out for moving λ by more than a
// standard deviation are the outliers that fell inside the threshold, not true inliers. On
// rendered F scenes with separate λ's (500 correspondences, half of them outliers), about one
// inlier in a hundred is such an outlier; of the left-out ones most are. They are out of
// `inlier_indices`, the reported λ's are nearer the truth over the scenes, and with the limit
// off nothing is left out.
TEST(EstimatePipeline, InfluentialInliersLeftOutAreOutliersInsideTheThreshold) {
  int left_out = 0, outliers_left_out = 0;
  double error_on = 0.0, error_off = 0.0;
  for (uint64_t seed = 1; seed <= 16; ++seed) {
    const Data d = make(synth::SceneType::General, -0.2, -0.4, 0.5, seed, 500);
    EstimateOptions o = options_for(ModelRequest::F, DistortionMode::Separate, seed);
    const auto on = estimate_two_view(d.input, o);
    o.refinement.influence_limit_sigmas = 0.0;
    const auto off = estimate_two_view(d.input, o);
    ASSERT_TRUE(on.found && off.found);
    const ModelEstimate& f = on.models.at(ModelKind::F);
    EXPECT_TRUE(off.models.at(ModelKind::F).influential_indices.empty());
    for (int i : f.influential_indices) {
      ++left_out;
      outliers_left_out += !d.scene.matches[i].inlier;
      EXPECT_FALSE(std::binary_search(f.inlier_indices.begin(), f.inlier_indices.end(), i));
    }
    error_on += std::abs(f.lambda1 + 0.2) + std::abs(f.lambda2 + 0.4);
    error_off += std::abs(off.models.at(ModelKind::F).lambda1 + 0.2) + std::abs(off.models.at(ModelKind::F).lambda2 + 0.4);
  }
  EXPECT_GE(left_out, 5);
  EXPECT_GE(outliers_left_out, 0.6 * left_out) << outliers_left_out << " of " << left_out;
  EXPECT_LT(error_on, error_off);
}
