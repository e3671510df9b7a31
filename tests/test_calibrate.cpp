// radmatch calibrate: tracks, the bundle adjustment and the whole pipeline on rendered
// sequences of one division-model camera (data-synth/sequence.h), the CLI's input handling.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>

#include "data-synth/sequence.h"
#include "geometry/rotation.h"
#include "pipeline/calibrate.h"
#include "pipeline/tracks.h"
#include "refine/bundle_adjustment.h"
#include "support/run.h"

namespace radmatch {
namespace {

using testing::make_temp_dir;
using testing::run_radmatch;
using testing::shell_quote;

TEST(Tracks, ChainsMatchesOfTheSameKeypointAcrossPairs) {
  TrackBuilder b;
  // Keypoint 7 of view 1 is matched from view 0 and to view 2: one track of three views.
  b.add_matches(0, 1, {{10, 10}, {50, 50}}, {{11, 10}, {52, 50}}, {3, 4}, {7, 8});
  b.add_matches(1, 2, {{11, 10}, {90, 90}}, {{12, 10}, {91, 90}}, {7, 9}, {1, 2});
  const auto three = b.tracks(3);
  ASSERT_EQ(three.size(), 1u);
  ASSERT_EQ(three[0].observations.size(), 3u);
  EXPECT_EQ(three[0].observations[2].view, 2);
  EXPECT_DOUBLE_EQ(three[0].observations[2].x.x(), 12.0);
  EXPECT_EQ(b.tracks(2).size(), 3u);
}

TEST(Tracks, AKeypointOfAViewJoinsOneTrackOnly) {
  TrackBuilder b;
  b.add_matches(0, 1, {{10, 10}}, {{11, 10}}, {1}, {5});
  // Another corner of view 0 matched to the same keypoint 5 of view 1: refused, not merged.
  b.add_matches(0, 1, {{200, 10}}, {{11, 10}}, {2}, {5});
  EXPECT_EQ(b.conflicts(), 1);
  EXPECT_EQ(b.tracks(2).size(), 1u);
}

// A synthetic bundle: random points seen by views moving forward, division-model projections
// with noise; the adjustment from a perturbed start must come back to the truth within its σ.
TEST(BundleAdjustment, RecoversLambdaAndFocalOfARenderedCameraWithinSigma) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);  // pixels
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double lambda = -0.3, focal = 0.9, s = 320.0;
  BundleState truth;
  truth.lambda = lambda;
  truth.focal = focal;
  for (int v = 0; v < 12; ++v)
    truth.poses.push_back({Eigen::Vector3d(0, 0.01 * v, 0), Eigen::Vector3d(0.02 * v, 0.01 * v, -0.15 * v)});
  for (int p = 0; p < 400; ++p) truth.points.emplace_back(3 * u(rng), 2 * u(rng), 6 + 3 * u(rng));
  std::vector<BundleObservation> obs;
  for (int p = 0; p < 400; ++p)
    for (int v = 0; v < 12; ++v) {
      const Eigen::Vector3d pc = rotation_of(truth.poses[v].rotation) * truth.points[p] + truth.poses[v].translation;
      Eigen::Vector2d x;
      if (!project_division(pc, lambda, focal, Eigen::Vector2d::Zero(), &x) || x.cwiseAbs().maxCoeff() > 1.0) continue;
      obs.push_back({v, p, x + Eigen::Vector2d(noise(rng), noise(rng)) / s});
    }
  BundleState start = truth;
  start.lambda = -0.1;
  start.focal = 1.0;
  // Scale gauge: view 11's translation keeps its length.
  BundleOptions o;
  o.scale_px = s;
  o.fixed_view = 0;
  o.scale_view = 11;
  const BundleResult r = bundle_adjust(obs, start, o);
  ASSERT_TRUE(r.usable);
  ASSERT_TRUE(r.lambda_sigma);
  EXPECT_LT(*r.lambda_sigma, 0.02);
  EXPECT_LT(std::abs(r.state.lambda - lambda), 3 * *r.lambda_sigma + 1e-4);
  EXPECT_LT(std::abs(r.state.focal - focal), 3 * *r.focal_sigma + 1e-4);
  EXPECT_NEAR(r.residual_sigma_px, 0.5, 0.1);
}

// A camera that never moves: every view the same pose, so nothing fixes the points' depths or λ
// against the focal length; there must be no σ.
TEST(BundleAdjustment, AStaticCameraHasNoSigma) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BundleState st;
  st.lambda = -0.2;
  st.focal = 1.0;
  for (int v = 0; v < 6; ++v) st.poses.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(v == 1 ? 1e-9 : 0, 0, 0)});
  st.poses[1].translation = Eigen::Vector3d(1, 0, 0) * 1e-9;
  std::vector<BundleObservation> obs;
  for (int p = 0; p < 200; ++p) {
    st.points.emplace_back(u(rng), u(rng), 5.0);
    Eigen::Vector2d x;
    ASSERT_TRUE(project_division(st.points.back(), st.lambda, st.focal, Eigen::Vector2d::Zero(), &x));
    for (int v = 0; v < 6; ++v) obs.push_back({v, p, x});
  }
  BundleOptions o;
  o.scale_px = 320;
  o.scale_view = 1;
  const BundleResult r = bundle_adjust(obs, st, o);
  EXPECT_FALSE(r.lambda_sigma && *r.lambda_sigma < 0.02);
}

std::string render_to_folder(const synth::SequenceParams& p) {
  const std::string dir = make_temp_dir();
  synth::write_sequence(dir, p, synth::render_sequence(p));
  return dir;
}

// Forward motion through the rendered room: the pairs' epipoles lie near the centre, yet the
// views together fix λ (the core case).
TEST(Calibrate, ForwardMotionFindsLambdaOfARenderedSequence) {
  synth::SequenceParams p;
  p.frames = 14;
  p.step = 0.07;
  const std::string dir = render_to_folder(p);
  CalibrateOptions o;
  o.pair.estimate.ransac.seed = 1;
  const CalibrateResult r = calibrate(dir, o);
  ASSERT_TRUE(r.found) << r.failure;
  ASSERT_TRUE(r.lambda_sigma);
  EXPECT_NEAR(r.lambda, p.lambda, std::max(0.01, 3 * *r.lambda_sigma)) << r.reason;
  if (r.lambda_determined) {
    EXPECT_NEAR(r.lambda, p.lambda, 3 * *r.lambda_sigma);
  }
  EXPECT_GE(r.tracks, 100);
  EXPECT_EQ(r.frames_read, p.frames);
  // Forward motion hardly fixes the focal length: a determined one must be right.
  if (r.focal_determined) {
    EXPECT_NEAR(r.focal_px, p.focal_n * 320.0, 3 * *r.focal_sigma_px);
  }

  // undistort --estimate on the same folder takes calibrate's λ (the pairs alone cannot tell).
  const std::string out = make_temp_dir() + "/out";
  const auto u = run_radmatch("undistort --estimate " + shell_quote(dir) + " --out " + shell_quote(out));
  ASSERT_EQ(u.exit_code, 0) << u.err;
  EXPECT_NE(u.out.find("calibrate:"), std::string::npos) << u.out;
  const auto j = nlohmann::json::parse(testing::read_text(out + "/radmatch-undistort.json"));
  const auto& cal = j.at("distortion").at("calibrated");
  EXPECT_NEAR(cal.at("lambda").get<double>(), p.lambda, 3 * cal.at("lambda_sigma").get<double>());
  EXPECT_DOUBLE_EQ(j.at("distortion").at("lambda").get<double>(), cal.at("lambda").get<double>());
  EXPECT_EQ(j.at("done").get<int>(), p.frames);
}

// A camera that only turns: the rotation-only model fixes λ and the focal length (the H case).
TEST(Calibrate, ATurningCameraIsCalibratedByTheRotationModel) {
  synth::SequenceParams p;
  p.motion = synth::SequenceMotion::Turn;
  p.frames = 8;
  p.turn_deg = 1.5;
  const std::string dir = render_to_folder(p);
  CalibrateOptions o;
  o.pair.estimate.ransac.seed = 1;
  const CalibrateResult r = calibrate(dir, o);
  ASSERT_TRUE(r.found) << r.failure;
  ASSERT_EQ(r.windows.size(), 1u);
  EXPECT_TRUE(r.windows[0].rotation_only);
  ASSERT_TRUE(r.lambda_sigma);
  EXPECT_NEAR(r.lambda, p.lambda, std::max(0.01, 3 * *r.lambda_sigma));
  EXPECT_NEAR(r.focal_px, p.focal_n * 320.0, 0.03 * p.focal_n * 320.0);
}

TEST(Calibrate, AStaticCameraIsNotDetermined) {
  synth::SequenceParams p;
  p.motion = synth::SequenceMotion::Static;
  p.frames = 8;
  const std::string dir = render_to_folder(p);
  CalibrateOptions o;
  const CalibrateResult r = calibrate(dir, o);
  EXPECT_FALSE(r.lambda_determined);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.failure.find("does not move"), std::string::npos) << r.failure;
}

TEST(CliCalibrate, RefusesMissingInputAndBadFramesOption) {
  auto r = run_radmatch("calibrate /nonexistent/folder");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/folder"), std::string::npos) << r.err;
  const std::string dir = make_temp_dir();
  r = run_radmatch("calibrate " + shell_quote(dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no images"), std::string::npos) << r.err;
  const std::string notvideo = dir + "/clip.mp4";
  std::ofstream(notvideo) << "not a video";
  r = run_radmatch("calibrate " + shell_quote(notvideo));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("clip.mp4"), std::string::npos) << r.err;
  r = run_radmatch("calibrate " + shell_quote(dir) + " --frames 9:3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
}

TEST(CliCalibrate, WritesTheReportWithLambdaAndItsSigma) {
  synth::SequenceParams p;
  p.frames = 8;
  p.step = 0.07;
  const std::string dir = render_to_folder(p);
  const std::string json = make_temp_dir() + "/cal.json";
  const auto r = run_radmatch("calibrate " + shell_quote(dir) + " --focal 288 --json " + shell_quote(json));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(testing::read_text(json));
  EXPECT_EQ(j["command"], "calibrate");
  EXPECT_EQ(j["frames_read"], 8);
  EXPECT_EQ(j["focal_source"], "option");
  EXPECT_TRUE(j["lambda"].is_number());
  EXPECT_TRUE(j.contains("lambda_sigma") && j.contains("lambda_determined"));
  EXPECT_NEAR(j["lambda"].get<double>(), p.lambda, 0.05);
  EXPECT_EQ(j["views"].size(), 8u);
  // The output may not replace the input.
  const auto again = run_radmatch("calibrate " + shell_quote(dir) + " --json " + shell_quote(dir));
  EXPECT_EQ(again.exit_code, 2);
}

// The lens exports carry calibrate's λ, focal length and centre, and are written only for a
// determined λ.
TEST(CliCalibrate, ExportsTheDeterminedLensAndNothingOtherwise) {
  synth::SequenceParams p;
  p.motion = synth::SequenceMotion::Turn;
  p.frames = 8;
  p.turn_deg = 1.5;
  const std::string dir = render_to_folder(p);
  const std::string out = make_temp_dir();
  const auto r = run_radmatch("calibrate " + shell_quote(dir) + " --seed 1 --json " + shell_quote(out + "/cal.json") +
                              " --export-opencv " + shell_quote(out + "/cam.yml") + " --export-colmap " +
                              shell_quote(out + "/cameras.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(testing::read_text(out + "/cal.json"));
  ASSERT_TRUE(j["lambda_determined"].get<bool>());
  ASSERT_TRUE(j["focal_determined"].get<bool>());  // a turning camera fixes it (the H case)
  cv::FileStorage fs(out + "/cam.yml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k;
  fs["camera_matrix"] >> k;
  EXPECT_NEAR(k.at<double>(0, 0), j["focal_px"].get<double>(), 1e-6);
  EXPECT_NEAR(k.at<double>(0, 2), j["center"][0].get<double>(), 1e-9);
  EXPECT_NEAR(static_cast<double>(fs["division_lambda"]), j["lambda"].get<double>(), 1e-9);
  EXPECT_EQ(static_cast<int>(fs["focal_is_nominal"]), 0);
  EXPECT_NE(testing::read_text(out + "/cameras.txt").find("FULL_OPENCV 640 480"), std::string::npos);

  // Four views of a forward motion: too few for two halves, so λ is not determined: no export.
  synth::SequenceParams q;
  q.frames = 4;
  q.step = 0.07;
  const std::string few = render_to_folder(q);
  const auto n = run_radmatch("calibrate " + shell_quote(few) + " --seed 1 --export-opencv " +
                              shell_quote(out + "/few.yml"));
  EXPECT_EQ(n.exit_code, 1) << n.err << n.out;
  EXPECT_NE(n.err.find("exports not written"), std::string::npos) << n.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/few.yml"));
}

}  // namespace
}  // namespace radmatch
