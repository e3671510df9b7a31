// Issue 37: λ's σ on a stereo rig whose two cameras have their own principal points. Each
// image's centre is its own nuisance (EstimateOptions::same_camera false), a given centre is
// exact, and a second radial term the residuals support adds the model's misfit.
#include <gtest/gtest.h>

#include <cmath>

#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"
#include "support/stereo_rig.h"

using namespace radmatch;
using radmatch::testing::render;
using radmatch::testing::StereoRig;

namespace {

EstimateInput input_of(const StereoRig& rig) {
  const radmatch::testing::RigMatches m = render(rig);
  EstimateInput in;
  for (ImageInfo* im : {&in.image1, &in.image2}) static_cast<ImageFrame&>(*im) = ImageFrame::for_image(rig.width, rig.height);
  in.x1 = m.x1;
  in.x2 = m.x2;
  return in;
}

EstimateOptions f_shared(uint64_t seed) {
  EstimateOptions o;
  o.model = ModelRequest::F;
  o.distortion = DistortionMode::Shared;
  o.ransac.seed = seed;
  return o;
}

// Is λ honest: not determined, or its 3σ interval holds the truth?
bool honest(const ModelEstimate& f, double truth) {
  const LambdaCertainty& c = f.lambda_certainty;
  return !c.determined || (c.sigma && std::abs(f.lambda1 - truth) <= 3.0 * c.sigma->x());
}

}  // namespace

// The EuRoC rig rendered through the division model (λ −0.22) about principal points 12 and 16 px
// off the image centre in different directions, a sideways baseline of 0.11 m. With the
// centres at the image centre λ is biased by about +0.08. The σ from before (one shift of both
// centres) calls it determined at 10σ and more; with each image's centre its own nuisance it
// is covered or not determined; with the principal points given, λ is right and determined.
TEST(StereoRigSigma, OffCentrePrincipalPointsAreCoveredOrNotDetermined) {
  constexpr double kTruth = -0.22;
  int confidently_wrong_before = 0, determined_given = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    StereoRig rig = StereoRig::euroc(kTruth);
    rig.seed = seed;
    const EstimateInput in = input_of(rig);
    EstimateOptions before = f_shared(seed);
    before.same_camera = true;
    before.misfit_sigma = false;
    const auto b = estimate_two_view(in, before);
    ASSERT_TRUE(b.found) << b.failure;
    const ModelEstimate& fb = b.models.at(ModelKind::F);
    EXPECT_GT(fb.lambda1, kTruth + 0.04) << "seed " << seed << ": the bias this test is about";
    confidently_wrong_before += !honest(fb, kTruth);

    const auto now = estimate_two_view(in, f_shared(seed));
    ASSERT_TRUE(now.found) << now.failure;
    const ModelEstimate& f = now.models.at(ModelKind::F);
    EXPECT_TRUE(honest(f, kTruth)) << "seed " << seed << ": " << f.lambda1 << " +- " << f.lambda_certainty.sigma->x();
    ASSERT_TRUE(f.lambda_certainty.sigma_center_images.has_value());
    // Moving the two centres apart is what λ trades against: each image's part is far above the
    // shared shift's.
    EXPECT_GT(f.lambda_certainty.sigma_center_images->col(0).minCoeff(), 3.0 * fb.lambda_certainty.sigma_center->x());

    // The principal points given: exact, no centre part, and λ right.
    EstimateInput given = in;
    given.image1.center = rig.cam1.principal;
    given.image2.center = rig.cam2.principal;
    EstimateOptions o = f_shared(seed);
    o.centers = {rig.cam1.principal, rig.cam2.principal};
    const auto g = estimate_two_view(given, o);
    ASSERT_TRUE(g.found) << g.failure;
    const ModelEstimate& fg = g.models.at(ModelKind::F);
    EXPECT_NEAR(fg.lambda1, kTruth, 0.03) << "seed " << seed;
    EXPECT_TRUE(honest(fg, kTruth)) << "seed " << seed;
    ASSERT_TRUE(fg.lambda_certainty.sigma_center.has_value());
    EXPECT_EQ(fg.lambda_certainty.sigma_center->x(), 0.0);
    determined_given += fg.lambda_certainty.determined;
  }
  EXPECT_GE(confidently_wrong_before, 2);
  EXPECT_GE(determined_given, 2);
}

// Each image's own part: image 1's is λ's change when image 1's centre alone moves by
// center_sigma_own along x and along y (in quadrature), and image 2's likewise; a given centre
// has no part, and --same-camera none at all. Noise-free correspondences of a plane on one side of the image (as a chessboard
// held there), H with a shared λ, as test_estimate_pipeline's shared-shift test.
TEST(StereoRigSigma, EachImagesCentrePartIsItsOwnCentresMove) {
  synth::SceneParams p;
  p.scene = synth::SceneType::Plane;
  p.lambda1 = p.lambda2 = -0.4;
  p.n = 2000;
  p.seed = 2;
  const synth::Scene scene = synth::generate(p);
  EstimateInput patch;
  static_cast<ImageFrame&>(patch.image1) = ImageFrame::for_image(p.width1, p.height1);
  static_cast<ImageFrame&>(patch.image2) = ImageFrame::for_image(p.width2, p.height2);
  for (const auto& m : scene.matches)
    if (const Eigen::Vector2d x = patch.image1.normalize(m.x1); x.x() > 0.3 && x.x() < 0.8 && std::abs(x.y()) < 0.3) {
      patch.x1.push_back(m.x1);
      patch.x2.push_back(m.x2);
    }
  ASSERT_GE(patch.x1.size(), 60u);
  EstimateOptions o;
  o.model = ModelRequest::H;
  o.distortion = DistortionMode::Shared;
  o.ransac.seed = 2;
  o.misfit_sigma = false;
  const auto base = estimate_two_view(patch, o);
  ASSERT_TRUE(base.found) << base.failure;
  const ModelEstimate& h = base.models.at(ModelKind::H);
  const LambdaCertainty& c = h.lambda_certainty;
  ASSERT_TRUE(c.sigma_center && c.sigma_center_images);
  // The whole centre part: the common move's and each image's own in quadrature.
  EXPECT_GT(c.sigma_center->x(), c.sigma_center_images->col(0).norm());
  for (int image = 0; image < 2; ++image) {
    double moved2 = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      EstimateInput shifted = patch;  // the centre moved by +shift: every pixel of that image by −shift
      for (Eigen::Vector2d& x : image == 0 ? shifted.x1 : shifted.x2) x[axis] -= o.center_sigma_own * patch.image1.scale;
      const auto r = estimate_two_view(shifted, o);
      ASSERT_TRUE(r.found) << r.failure;
      moved2 += std::pow(r.models.at(ModelKind::H).lambda1 - h.lambda1, 2);
    }
    const double part = (*c.sigma_center_images)(image, 0);
    EXPECT_NEAR(std::sqrt(moved2), part, 0.15 * part) << "image " << image + 1;
  }
  // Image 1's centre given: only image 2's part remains.
  EstimateOptions known = o;
  known.centers[0] = patch.image1.center;
  const auto k = estimate_two_view(patch, known);
  ASSERT_TRUE(k.found) << k.failure;
  const LambdaCertainty& kc = k.models.at(ModelKind::H).lambda_certainty;
  ASSERT_TRUE(kc.sigma_center_images.has_value());
  EXPECT_EQ((*kc.sigma_center_images)(0, 0), 0.0);
  EXPECT_NEAR((*kc.sigma_center_images)(1, 0), (*c.sigma_center_images)(1, 0), 1e-9);
  // --same-camera: no own parts.
  EstimateOptions one = o;
  one.same_camera = true;
  const auto s = estimate_two_view(patch, one);
  ASSERT_TRUE(s.found) << s.failure;
  EXPECT_FALSE(s.models.at(ModelKind::H).lambda_certainty.sigma_center_images.has_value());
}

// The model-misfit term: a lens with OpenCV's k1 + k2 (the EuRoC lens's, about the image
// centre, so that the centre plays no part) leaves radial structure one λ cannot fit, and the
// second radial term finds it; the division-model lens leaves none.
TEST(StereoRigSigma, SecondRadialTermFindsAK2LensNotADivisionLens) {
  int found_k2 = 0, found_division = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    for (const bool radtan : {true, false}) {
      StereoRig rig = StereoRig::euroc(-0.22);
      rig.cam1.principal = rig.cam2.principal = Eigen::Vector2d((rig.width - 1) / 2.0, (rig.height - 1) / 2.0);
      rig.cam1.radtan = rig.cam2.radtan = radtan;
      rig.baseline = Eigen::Vector3d(-0.3, 0.05, 0.4);  // a general motion, the misfit not hidden by a sideways one
      rig.noise_px = 0.1;
      rig.n = 600;
      rig.seed = seed;
      EstimateOptions o = f_shared(seed);
      o.centers = {rig.cam1.principal, rig.cam2.principal};
      const auto r = estimate_two_view(input_of(rig), o);
      ASSERT_TRUE(r.found) << r.failure;
      const LambdaCertainty& c = r.models.at(ModelKind::F).lambda_certainty;
      ASSERT_TRUE(c.sigma_misfit.has_value());
      const bool structure = c.sigma_misfit->x() > 0.0;
      (radtan ? found_k2 : found_division) += structure;
      if (structure) {
        ASSERT_TRUE(c.sigma && c.sigma_fit && c.sigma_center);
        EXPECT_NEAR(c.sigma->x(), std::sqrt(std::pow(c.sigma_fit->x(), 2) + std::pow(c.sigma_misfit->x(), 2)), 1e-12);
      }
    }
  }
  EXPECT_EQ(found_k2, 3);
  EXPECT_EQ(found_division, 0);
}
