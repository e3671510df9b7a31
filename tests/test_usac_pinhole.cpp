// OpenCV's USAC as the pinhole search (pipeline/usac_pinhole.h, EstimateOptions::pinhole_search):
// the model mapped back into radmatch's normalised units against the ground truth, its inliers
// by radmatch's residuals, and which search the estimate says ran.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "data-synth/synth.h"
#include "geometry/pixel_error.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/usac_pinhole.h"

using namespace radmatch;

namespace {

struct Scene {
  synth::Scene scene;
  TwoViewData data;  // normalised, as the estimators see it
  EstimateInput input;
};

// Two images of different sizes (so s1 ≠ s2: a mix-up of the two scales shows), λ = 0.
Scene make(synth::SceneType type, uint64_t seed, double outliers = 0.4) {
  synth::SceneParams p;
  p.scene = type;
  p.width1 = 1200;
  p.height1 = 900;
  p.width2 = 800;
  p.height2 = 600;
  p.noise_px = 0.5;
  p.outlier_fraction = outliers;
  p.n = 300;
  p.seed = seed;
  Scene s{synth::generate(p), {}, {}};
  const DivisionCamera& c1 = s.scene.truth.cam1;
  const DivisionCamera& c2 = s.scene.truth.cam2;
  s.data.s1 = c1.scale;
  s.data.s2 = c2.scale;
  for (const DivisionCamera* c : {&c1, &c2}) {
    ImageInfo im;
    im.width = c->width;
    im.height = c->height;
    im.center = c->center;
    im.scale = c->scale;
    (c == &c1 ? s.input.image1 : s.input.image2) = im;
  }
  for (const auto& m : s.scene.matches) {
    s.data.x1.push_back(c1.normalize(m.x1));
    s.data.x2.push_back(c2.normalize(m.x2));
    s.input.x1.push_back(m.x1);
    s.input.x2.push_back(m.x2);
  }
  return s;
}

// The median pixel residual of `model` over the true inliers (radmatch's F or H distance).
double median_inlier_error(const Scene& s, ModelKind kind, const TwoViewModel& model) {
  const Eigen::Matrix3d inverse = kind == ModelKind::H ? Eigen::Matrix3d(model.M.inverse()) : Eigen::Matrix3d::Zero();
  std::vector<double> e;
  for (size_t i = 0; i < s.scene.matches.size(); ++i) {
    if (!s.scene.matches[i].inlier) continue;
    const double d2 = kind == ModelKind::F
                          ? f_distance2(model.M, 0, 0, s.data.x1[i], s.data.x2[i], s.data.s1, s.data.s2)
                          : h_distance2(model.M, inverse, 0, 0, s.data.x1[i], s.data.x2[i], s.data.s1, s.data.s2);
    e.push_back(std::sqrt(d2));
  }
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

// The recall and precision of `inliers` against the scene's truth.
std::pair<double, double> quality(const Scene& s, const std::vector<int>& inliers) {
  int n_true = 0, hit = 0;
  for (const auto& m : s.scene.matches) n_true += m.inlier;
  for (int i : inliers) hit += s.scene.matches[i].inlier;
  return {static_cast<double>(hit) / n_true, inliers.empty() ? 0.0 : static_cast<double>(hit) / inliers.size()};
}

}  // namespace

// The model comes back in normalised units: its residuals on the true inliers are the noise's
// (σ = 0.5 px), not those of a matrix left in pixels or scaled with the other image's s.
TEST(UsacPinhole, HomographyInNormalisedUnitsFitsTheTrueInliers) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene s = make(synth::SceneType::Plane, seed);
    const auto m = usac_pinhole_model(s.data, ModelKind::H, 3.0, 0.999, 10000, seed);
    ASSERT_TRUE(m) << seed;
    EXPECT_NEAR(m->M.norm(), 1.0, 1e-12);
    EXPECT_EQ(m->lambda1, 0.0);
    EXPECT_EQ(m->lambda2, 0.0);
    EXPECT_LT(median_inlier_error(s, ModelKind::H, *m), 1.0) << seed;
    // The true H (unit norm) up to sign.
    const Eigen::Matrix3d truth = *s.scene.truth.H;
    const double sign = m->M.cwiseProduct(truth).sum() < 0 ? -1.0 : 1.0;
    EXPECT_LT((sign * m->M - truth).norm(), 0.02) << seed;
  }
}

TEST(UsacPinhole, FundamentalInNormalisedUnitsFitsTheTrueInliers) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene s = make(synth::SceneType::General, seed);
    const auto m = usac_pinhole_model(s.data, ModelKind::F, 2.0, 0.999, 10000, seed);
    ASSERT_TRUE(m) << seed;
    EXPECT_NEAR(m->M.norm(), 1.0, 1e-12);
    EXPECT_LT(median_inlier_error(s, ModelKind::F, *m), 1.0) << seed;
    EXPECT_LT(std::abs(m->M.determinant()), 1e-6) << seed;  // rank 2
  }
}

// usac_search's inliers and cost are radmatch's (the estimator's residuals at its threshold).
TEST(UsacPinhole, SearchResultHasTheEstimatorsInliersAndCost) {
  const Scene s = make(synth::SceneType::Plane, 4);
  EstimatorSettings settings;
  settings.kind = ModelKind::H;
  settings.distortion = DistortionMode::None;
  settings.threshold_px = 3.0;
  const TwoViewEstimator est(s.data, default_solver(ModelKind::H, DistortionMode::None), settings);
  RansacOptions ro;
  ro.threshold = 3.0;
  const auto r = usac_search(est, s.data, ModelKind::H, ro);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.inliers, inliers_of(est, r.model, 3.0));
  EXPECT_DOUBLE_EQ(r.cost, msac_cost(est, r.model, 3.0));
  const auto [recall, precision] = quality(s, r.inliers);
  EXPECT_GT(recall, 0.95);
  EXPECT_GT(precision, 0.95);
  // 60 % inliers, 4-point samples, confidence 0.999: k = log(0.001) / log(1 − 0.6⁴) ≈ 50.
  EXPECT_GT(r.iterations, 20);
  EXPECT_LT(r.iterations, 100);
}

TEST(UsacPinhole, TooFewPointsGiveNoModel) {
  Scene s = make(synth::SceneType::Plane, 5);
  s.data.x1.resize(3);
  s.data.x2.resize(3);
  EXPECT_FALSE(usac_pinhole_model(s.data, ModelKind::H, 3.0, 0.999, 1000, 0));
}

// The estimate says which search gave its pinhole model, and either recovers the plane.
TEST(UsacPinhole, EstimateReportsWhichPinholeSearchRan) {
  const Scene s = make(synth::SceneType::Plane, 6);
  EstimateOptions o;
  o.model = ModelRequest::H;
  o.distortion = DistortionMode::None;
  o.ransac.seed = 6;
  for (const PinholeSearch search : {PinholeSearch::Usac, PinholeSearch::Radmatch}) {
    o.pinhole_search.set(ModelKind::H, search);
    const TwoViewEstimate e = estimate_two_view(s.input, o);
    ASSERT_TRUE(e.found);
    const ModelEstimate& m = e.models.at(ModelKind::H);
    EXPECT_EQ(m.pinhole_search, pinhole_search_name(search));
    const auto [recall, precision] = quality(s, m.inlier_indices);
    EXPECT_GT(recall, 0.95);
    EXPECT_GT(precision, 0.95);
  }
  // With λ estimated the distortion test's pinhole alternative is the one reported.
  o.distortion = DistortionMode::Shared;
  o.pinhole_search.set(ModelKind::H, PinholeSearch::Usac);
  const TwoViewEstimate shared = estimate_two_view(s.input, o);
  ASSERT_TRUE(shared.found);
  EXPECT_EQ(shared.models.at(ModelKind::H).pinhole_search, "usac_magsac");
  ASSERT_TRUE(shared.models.at(ModelKind::H).distortion_test);
}

TEST(UsacPinhole, NamesRoundTrip) {
  for (const PinholeSearch s : {PinholeSearch::Usac, PinholeSearch::Radmatch})
    EXPECT_EQ(parse_pinhole_search(pinhole_search_name(s)), s);
  EXPECT_THROW(parse_pinhole_search("lmeds"), std::exception);
}
