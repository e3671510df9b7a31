// `radmatch pair` end to end on small rendered pairs (known λ, F, H), its pictures, and
// every kind of bad input.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "geometry/pixel_error.h"
#include "support/exif_jpeg.h"
#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;
namespace synth = radmatch::synth;

namespace {


class CliPair : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // Renders a pair, writes image1.jpg and image2.jpg; returns the truth.
  synth::SceneTruth render(synth::SceneType type, double l1, double l2, uint64_t seed, int w = 480, int h = 360) {
    synth::SceneParams p;
    p.scene = type;
    p.width1 = p.width2 = w;
    p.height1 = p.height2 = h;
    p.lambda1 = l1;
    p.lambda2 = l2;
    p.n = 0;
    p.seed = seed;
    const synth::SceneTruth truth = synth::generate(p).truth;
    synth::RenderOptions ro;
    ro.supersample = 2;
    const synth::RenderedScene r = synth::render_scene(truth, ro);
    cv::imwrite(path("image1.jpg"), r.image1, {cv::IMWRITE_JPEG_QUALITY, 92});
    cv::imwrite(path("image2.jpg"), r.image2, {cv::IMWRITE_JPEG_QUALITY, 92});
    return truth;
  }
  std::string images() const { return shell_quote(path("image1.jpg")) + " " + shell_quote(path("image2.jpg")); }

  std::string dir_;
};

// Share of the model's inliers that the true geometry (through the true λs) confirms.
double true_share(const nlohmann::json& j, const std::string& kind, const synth::SceneTruth& t, double tol_px) {
  const auto& m = j.at("models").at(kind);
  int good = 0, n = 0;
  const Eigen::Matrix3d H = t.H ? *t.H : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Hi = H.inverse();
  for (int i : m.at("inlier_indices")) {
    const auto& r = j.at("matches").at(i);
    const Eigen::Vector2d a = t.cam1.normalize({r[0].get<double>(), r[1].get<double>()});
    const Eigen::Vector2d b = t.cam2.normalize({r[2].get<double>(), r[3].get<double>()});
    const double l1 = t.cam1.lambda, l2 = t.cam2.lambda;
    const double d2 = kind == "F" ? radmatch::f_distance2(*t.F, l1, l2, a, b, t.cam1.scale, t.cam2.scale)
                                  : radmatch::h_distance2(H, Hi, l1, l2, a, b, t.cam1.scale, t.cam2.scale);
    good += d2 < tol_px * tol_px;
    ++n;
  }
  return n ? static_cast<double>(good) / n : 0.0;
}

}  // namespace

TEST_F(CliPair, GeneralSceneRecoversSharedLambdaWithTrueInliers) {
  const auto truth = render(synth::SceneType::General, -0.3, -0.3, 2);
  const auto r = run_radmatch("pair " + images() + " --model F --json - --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("command"), "pair");
  const auto& F = j.at("models").at("F");
  EXPECT_NEAR(F.at("lambda").at(0).get<double>(), -0.3, 0.02);
  EXPECT_GE(F.at("inliers").get<int>(), 50);
  EXPECT_GE(true_share(j, "F", truth, 2.5), 0.9);
  // Front-end facts and stages.
  EXPECT_TRUE(j.at("matcher") == "ncc" || j.at("matcher") == "sift");
  EXPECT_EQ(j.at("matcher_requested"), "auto");
  EXPECT_GT(j.at("keypoints").at(0).get<int>(), 100);
  EXPECT_EQ(j.at("putative_matches").get<size_t>(), j.at("matches").size());
  EXPECT_EQ(j.at("exif_orientation"), nlohmann::json({1, 1}));
  for (const char* stage : {"decode", "detect", "match", "estimate_F", "total"}) EXPECT_TRUE(j.at("timing_ms").contains(stage)) << stage;
  EXPECT_NE(r.err.find("matcher"), std::string::npos);  // the summary went to stderr with --json -
}

TEST_F(CliPair, PlaneRecoversSeparateLambdasBothMatchers) {
  const auto truth = render(synth::SceneType::Plane, -0.2, -0.4, 2);
  for (const char* matcher : {"ncc", "sift"}) {
    const auto r = run_radmatch("pair " + images() + " --model H --distortion separate --json - --matcher " + matcher);
    ASSERT_EQ(r.exit_code, 0) << matcher << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("matcher"), matcher);
    const auto& H = j.at("models").at("H");
    EXPECT_NEAR(H.at("lambda").at(0).get<double>(), -0.2, 0.02) << matcher;
    EXPECT_NEAR(H.at("lambda").at(1).get<double>(), -0.4, 0.02) << matcher;
    EXPECT_GE(true_share(j, "H", truth, 2.5), 0.9) << matcher;
  }
}

TEST_F(CliPair, PicturesAndUndistortedImages) {
  render(synth::SceneType::Plane, -0.25, -0.25, 3);
  const auto r = run_radmatch("pair " + images() + " --model H --draw " + shell_quote(path("d.png")) + " --draw-undistorted " +
                              shell_quote(path("u.png")) + " --undistort " + shell_quote(path("und")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("H:"), std::string::npos);
  const cv::Mat d = cv::imread(path("d.png")), u = cv::imread(path("u.png"));
  EXPECT_EQ(d.cols, 960);
  EXPECT_EQ(d.rows, 360);
  // Inliers are drawn in green: some pixels must be clearly green.
  cv::Mat green;
  cv::inRange(d, cv::Scalar(0, 180, 0), cv::Scalar(120, 255, 120), green);
  EXPECT_GT(cv::countNonZero(green), 500);
  const cv::Mat u1 = cv::imread(path("und/image1_undistorted.png"));
  // Barrel undistorted with every pixel kept (undistort's --fit full): a larger canvas whose
  // edge middles are empty, since the corners go out further than the edge middles.
  EXPECT_GT(u1.cols, 480);
  EXPECT_GT(u1.rows, 360);
  EXPECT_EQ(u1.at<cv::Vec3b>(u1.rows / 2, 0), cv::Vec3b(0, 0, 0));
  EXPECT_NE(u1.at<cv::Vec3b>(u1.rows / 2, u1.cols / 2), cv::Vec3b(0, 0, 0));
  EXPECT_GE(u.rows, u1.rows);  // the drawing shows the undistorted images side by side
  EXPECT_GE(u.cols, 2 * u1.cols - 2);
}

TEST_F(CliPair, GreySixteenBitAndExifRotatedInputsAreReported) {
  render(synth::SceneType::Plane, -0.2, -0.2, 4);
  cv::Mat a = cv::imread(path("image1.jpg"), cv::IMREAD_GRAYSCALE), a16;
  a.convertTo(a16, CV_16U, 257.0);
  cv::imwrite(path("a16.png"), a16);
  const auto r = run_radmatch("pair " + shell_quote(path("a16.png")) + " " + shell_quote(path("image2.jpg")) + " --model H --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("source_depth_bits"), nlohmann::json({16, 8}));
  // Stored turned a quarter anticlockwise with EXIF orientation 6 (display turned clockwise):
  // radmatch sees the upright picture and says so.
  cv::Mat colour = cv::imread(path("image1.jpg")), stored;
  cv::rotate(colour, stored, cv::ROTATE_90_COUNTERCLOCKWISE);
  const auto bytes = radmatch::testing::jpeg_with_orientation(stored, 6);
  std::ofstream(path("turned.jpg"), std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const auto t = run_radmatch("pair " + shell_quote(path("turned.jpg")) + " " + shell_quote(path("image2.jpg")) + " --model H --json -");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto jt = nlohmann::json::parse(t.out);
  EXPECT_EQ(jt.at("exif_orientation"), nlohmann::json({6, 1}));
  EXPECT_EQ(jt.at("images").at(0).at("width"), 480);
  EXPECT_EQ(jt.at("images").at(0).at("height"), 360);
  EXPECT_NE(t.err.find("EXIF orientation 6 applied"), std::string::npos) << t.err;
  EXPECT_NEAR(jt.at("models").at("H").at("lambda").at(0).get<double>(), -0.2, 0.03);
}

TEST_F(CliPair, ExifFocalLengthsGiveThePoseWhenAsked) {
  const auto truth = render(synth::SceneType::General, -0.3, -0.3, 2);
  // The 35 mm equivalents of the true focal lengths, rounded to whole mm as EXIF stores them.
  const double diagonal_ratio = std::hypot(480.0, 360.0) / std::hypot(36.0, 24.0);
  const int f35[] = {static_cast<int>(std::lround(truth.focal1_px / diagonal_ratio)),
                     static_cast<int>(std::lround(truth.focal2_px / diagonal_ratio))};
  for (int k = 0; k < 2; ++k) {
    const std::string name = k == 0 ? "image1" : "image2";
    const auto bytes = radmatch::testing::jpeg_with_exif(cv::imread(path(name + ".jpg")), 1, f35[k]);
    std::ofstream(path(name + "_exif.jpg"), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const std::string exif_images = shell_quote(path("image1_exif.jpg")) + " " + shell_quote(path("image2_exif.jpg"));
  const auto r = run_radmatch("pair " + exif_images + " --json - --seed 1 --exif-focal");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("exif_focal_35mm"), nlohmann::json({f35[0], f35[1]}));
  ASSERT_TRUE(j.at("models").contains("E")) << r.out.substr(0, 2000);
  const auto& E = j.at("models").at("E");
  EXPECT_EQ(E.at("focal_source"), "exif_35mm");
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(E.at("focal_px").at(k).get<double>(), f35[k] * diagonal_ratio, 1e-9);
  const double true_angle = Eigen::AngleAxisd(truth.R).angle() * 180.0 / M_PI;
  EXPECT_NEAR(E.at("rotation_deg").get<double>(), true_angle, 0.5);
  EXPECT_NE(r.err.find("focal lengths from EXIF"), std::string::npos) << r.err;
  // Not asked for, or overridden by --focal: F, or E with the given focal length.
  const auto off = nlohmann::json::parse(run_radmatch("pair " + exif_images + " --json - --seed 1").out);
  EXPECT_EQ(off.at("exif_focal_35mm"), nlohmann::json({f35[0], f35[1]}));
  EXPECT_TRUE(off.at("models").contains("F"));
  EXPECT_FALSE(off.at("models").contains("E"));
  const auto given = nlohmann::json::parse(run_radmatch("pair " + exif_images + " --json - --seed 1 --exif-focal --focal 500").out);
  EXPECT_EQ(given.at("models").at("E").at("focal_source"), "option");
  EXPECT_EQ(given.at("models").at("E").at("focal_px").at(0).get<double>(), 500.0);
  // Only one image with a focal length: no E.
  const auto one = nlohmann::json::parse(run_radmatch("pair " + shell_quote(path("image1_exif.jpg")) + " " +
                                                      shell_quote(path("image2.jpg")) + " --json - --seed 1 --exif-focal").out);
  EXPECT_EQ(one.at("exif_focal_35mm"), nlohmann::json({nlohmann::json(f35[0]), nlohmann::json(nullptr)}));
  EXPECT_FALSE(one.at("models").contains("E"));
}

TEST_F(CliPair, GuidedRematchingAddsTrueCorrelationMatchesAfterSift) {
  const auto truth = render(synth::SceneType::General, -0.3, -0.3, 3);
  const auto r = run_radmatch("pair " + images() + " --matcher sift --model F --json - --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("guided"));
  EXPECT_GT(j.at("guided").at("matches").get<int>(), 20);
  const int before = j.at("guided").at("inliers_before").get<int>();
  EXPECT_GT(j.at("models").at("F").at("inliers").get<int>(), before);
  EXPECT_GE(true_share(j, "F", truth, 2.5), 0.9);  // the added matches are true ones
  // The first estimate's time is a stage of its own; the stages add up to the total.
  const auto& t = j.at("timing_ms");
  ASSERT_TRUE(t.contains("estimate_before_guided"));
  EXPECT_GT(t.at("estimate_before_guided").get<double>(), 0.0);
  double stages = 0.0;
  for (const auto& [stage, ms] : t.items())
    if (stage != "total") stages += ms.get<double>();
  EXPECT_LE(stages, t.at("total").get<double>());
  EXPECT_GE(stages, 0.8 * t.at("total").get<double>());
  const auto off = nlohmann::json::parse(run_radmatch("pair " + images() + " --matcher sift --model F --json - --seed 1 --no-guided").out);
  EXPECT_FALSE(off.contains("guided"));
  EXPECT_FALSE(off.at("timing_ms").contains("estimate_before_guided"));
  EXPECT_EQ(off.at("models").at("F").at("inliers").get<int>(), before);
  // Not after a correlation model.
  const auto ncc = nlohmann::json::parse(run_radmatch("pair " + images() + " --matcher ncc --model F --json - --seed 1").out);
  EXPECT_FALSE(ncc.contains("guided"));
  EXPECT_FALSE(j.contains("guided_skipped"));
}

TEST_F(CliPair, GuidedRematchingDoesNotFollowAPossibleChanceFit) {
  // Two unrelated scenes: whatever F the few SIFT matches give is a chance fit.
  for (const char* scene : {"general --seed 3", "plane --seed 4"}) {
    const auto s = run_radmatch(std::string("synth --render --size1 480x360 --size2 480x360 --lambda1 -0.3 --lambda2 -0.3 --scene ") +
                                scene + " --out " + shell_quote(path(scene[0] == 'g' ? "a" : "b")));
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  const std::string unrelated = shell_quote(path("a/image1.png")) + " " + shell_quote(path("b/image2.png"));
  // With 300 samples a clean one was unlikely at the model's inlier ratio: no guided re-matching.
  const auto r = run_radmatch("pair " + unrelated + " --matcher sift --model F --json - --seed 1 --max-iterations 300");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("models").at("F").at("iterations").get<int>(), 300);
  EXPECT_FALSE(j.contains("guided"));
  ASSERT_TRUE(j.contains("guided_skipped"));
  EXPECT_NE(j.at("guided_skipped").get<std::string>().find("chance fit"), std::string::npos);
  EXPECT_FALSE(j.at("timing_ms").contains("estimate_before_guided"));
  // Left to its adaptive termination the search draws enough samples for its model's ratio,
  // and guided re-matching follows (the model is then as well founded as RANSAC can say).
  const auto full = nlohmann::json::parse(run_radmatch("pair " + unrelated + " --matcher sift --model F --json - --seed 1").out);
  EXPECT_TRUE(full.contains("guided"));
  EXPECT_FALSE(full.contains("guided_skipped"));
}

TEST_F(CliPair, BadInputIsAClearErrorNeverACrash) {
  render(synth::SceneType::Plane, -0.2, -0.2, 5);
  std::ofstream(path("text.png")) << "not an image\n";
  std::ofstream(path("empty.jpg"));
  {
    std::ifstream in(path("image1.jpg"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path("cut.jpg"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  cv::imwrite(path("tiny.png"), cv::Mat(20, 20, CV_8UC1, cv::Scalar(7)));
  const std::string b = shell_quote(path("image2.jpg"));
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {shell_quote(path("missing.jpg")) + " " + b, "missing.jpg: no such file"},
      {shell_quote(path("text.png")) + " " + b, "text.png: not an image"},
      {shell_quote(path("empty.jpg")) + " " + b, "empty.jpg: empty file"},
      {shell_quote(path("cut.jpg")) + " " + b, "cut.jpg: truncated JPEG"},
      {shell_quote(path("tiny.png")) + " " + b, "tiny.png: image is 20x20"},
      {b + " " + b, "the same file twice"},
      {shell_quote(path("image1.jpg")) + " " + b + " --draw " + shell_quote(path("out.xyz")), "not an image format"},
      {shell_quote(path("image1.jpg")) + " " + b + " --draw " + b, "would overwrite an input"},
      {shell_quote(path("image1.jpg")) + " " + b + " --window 0x5", "--window"},
  };
  for (const auto& c : cases) {
    const auto r = run_radmatch("pair " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  }
  // The same picture under two names: no motion to estimate.
  std::filesystem::copy_file(path("image2.jpg"), path("copy.jpg"));
  auto r = run_radmatch("pair " + b + " " + shell_quote(path("copy.jpg")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("identical"), std::string::npos) << r.err;
}

TEST_F(CliPair, UniformOrTooSmallForTheWindowIsNoModel) {
  cv::imwrite(path("flat1.png"), cv::Mat(200, 300, CV_8UC3, cv::Scalar(90, 90, 90)));
  cv::imwrite(path("flat2.png"), cv::Mat(200, 300, CV_8UC3, cv::Scalar(91, 91, 91)));
  auto r = run_radmatch("pair " + shell_quote(path("flat1.png")) + " " + shell_quote(path("flat2.png")) + " --json " + shell_quote(path("r.json")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("no model"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(radmatch::testing::read_text(path("r.json")));
  EXPECT_TRUE(j.contains("error"));
  EXPECT_EQ(j.at("keypoints"), nlohmann::json({0, 0}));
  // 60×45 images, smaller than the 100 px window: they work or say no model, cleanly.
  render(synth::SceneType::Plane, -0.2, -0.2, 6, 60, 45);
  r = run_radmatch("pair " + images() + " --window 100");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.exit_code << " " << r.err;
  if (r.exit_code == 1) {
    EXPECT_NE(r.out.find("no model"), std::string::npos) << r.out;
  }
}

// --center1/--center2 (issue 37): the given principal points are the images' centres in the
// report, exact in λ's σ (no own centre part for them); a centre outside its image is a one-line
// error naming the file (exit 2). --rig says in the report that one λ is assumed for two cameras.
TEST_F(CliPair, GivenCentresAreExactAndRigIsReported) {
  render(synth::SceneType::General, -0.3, -0.3, 2);
  auto r = run_radmatch("pair " + images() + " --model F --json - --seed 1 --center1 236.5,181 --center2 243,178.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("images").at(0).at("center"), nlohmann::json({236.5, 181.0}));
  EXPECT_EQ(j.at("images").at(1).at("center"), nlohmann::json({243.0, 178.5}));
  const auto& F = j.at("models").at("F");
  ASSERT_TRUE(F.contains("lambda_sigma_center_images")) << F.dump();
  EXPECT_EQ(F.at("lambda_sigma_center_images"), nlohmann::json({{0.0, 0.0}, {0.0, 0.0}}));
  EXPECT_EQ(F.at("lambda_sigma_center").at(0).get<double>(), 0.0);
  EXPECT_FALSE(j.contains("rig"));
  // Not given: each image has its own part.
  r = run_radmatch("pair " + images() + " --model F --json - --seed 1 --rig");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_GT(j.at("models").at("F").at("lambda_sigma_center_images").at(0).at(0).get<double>(), 0.0);
  EXPECT_EQ(j.at("rig"), nlohmann::json({{"cameras", 2}, {"shared_lambda_assumed", true}, {"source", "option"}}));
  EXPECT_NE(r.err.find("one lambda assumed for both lenses"), std::string::npos) << r.err;
  r = run_radmatch("pair " + images() + " --center2 480,10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("image2.jpg: --center2 480,10 lies outside the 480x360 image"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = run_radmatch("pair " + images() + " --rig --same-camera");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}
