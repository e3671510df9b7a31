// `radmatch undistort` / `radmatch distort` end to end: folders mirrored with formats and bit
// depths kept, the distortion from options or a report, exports, and refused usage.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "data-synth/chart.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;
using imaging::FitMode;
using imaging::WarpDirection;

namespace {

class CliUndistort : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }
  std::string q(const std::string& name) const {  // quoted for the shell
    std::string s(1, '\'');
    s += p(name);
    s += '\'';
    return s;
  }
  nlohmann::json sidecar(const std::string& out, const std::string& command = "undistort") const {
    return nlohmann::json::parse(read_text(p(out) + "/radmatch-" + command + ".json"));
  }
  std::string dir_;
};

cv::Mat read(const std::string& path) { return cv::imread(path, cv::IMREAD_UNCHANGED); }

}  // namespace

TEST_F(CliUndistort, MirrorsTheFolderTreeKeepingFormatsAndBitDepth) {
  const cv::Mat rgb = synth::render_texture(160, 120, CV_8UC3, 1);
  const cv::Mat deep = synth::render_texture(120, 90, CV_16UC1, 2);
  write_image(p("in/a.jpg"), rgb);
  write_image(p("in/sub/b.png"), deep);
  write_image(p("in/sub/deeper/c.tif"), rgb);
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("out") + " -r --lambda -0.2 --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("3 done, 0 skipped, 0 failed"), std::string::npos) << r.out;
  EXPECT_EQ(files_under(p("out")), (std::vector<std::string>{"a.jpg", "radmatch-undistort.json", "sub/b.png",
                                                              "sub/deeper/c.tif"}));
  // Lossless formats hold exactly the warp (16-bit stays 16-bit); JPEG holds it closely.
  const cv::Mat b = read(p("out/sub/b.png"));
  ASSERT_EQ(b.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(b, expected_warp(deep, -0.2, WarpDirection::Undistort), cv::NORM_INF), 0.0);
  const cv::Mat c = read(p("out/sub/deeper/c.tif"));
  EXPECT_EQ(cv::norm(c, expected_warp(rgb, -0.2, WarpDirection::Undistort), cv::NORM_INF), 0.0);
  const cv::Mat a = read(p("out/a.jpg"));
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_LT(cv::norm(a, expected_warp(read(p("in/a.jpg")), -0.2, WarpDirection::Undistort), cv::NORM_L1) / a.total(), 6.0);
  const auto j = sidecar("out");
  EXPECT_EQ(j.at("done"), 3);
  EXPECT_EQ(j.at("distortion").at("lambda"), -0.2);
  EXPECT_EQ(j.at("sizes").size(), 2u);  // two image sizes, one table each
}

TEST_F(CliUndistort, DistortThenUndistortReturnsTheImage) {
  const cv::Mat ideal = synth::render_texture(200, 150, CV_8UC1, 3, 0.0);
  write_image(p("in/x.png"), ideal);
  ASSERT_EQ(run_radmatch("distort " + q("in/x.png") + " --out " + q("d") + " --lambda -0.25").exit_code, 0);
  ASSERT_EQ(run_radmatch("undistort " + q("d/x.png") + " --out " + q("u") + " --lambda -0.25").exit_code, 0);
  const cv::Mat back = read(p("u/x.png"));
  const cv::Rect inner(20, 15, 160, 120);
  cv::Mat diff;
  cv::absdiff(ideal(inner), back(inner), diff);
  EXPECT_LT(cv::mean(diff)[0], 1.0);
  // --inverse is distort.
  ASSERT_EQ(run_radmatch("undistort --inverse " + q("in/x.png") + " --out " + q("i") + " --lambda -0.25").exit_code, 0);
  EXPECT_EQ(read_text(p("i/x.png")), read_text(p("d/x.png")));
  EXPECT_TRUE(fs::exists(p("i/radmatch-distort.json")));
}

TEST_F(CliUndistort, LambdaInPixelsIsTheSameModel) {
  write_image(p("in/x.png"), synth::render_texture(200, 100, CV_8UC3, 4));
  ASSERT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("a") + " --lambda -0.3").exit_code, 0);
  // s = max(W, H)/2 = 100: λ_px = λ/s².
  ASSERT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("b") + " --lambda-px -0.00003").exit_code, 0);
  EXPECT_EQ(read_text(p("a/x.png")), read_text(p("b/x.png")));
}

TEST_F(CliUndistort, FitModesChangeTheOutputSize) {
  write_image(p("in/x.png"), synth::render_texture(160, 120, CV_8UC3, 5));
  for (const std::string fit : {"crop", "full", "same"}) {
    const auto r = run_radmatch("undistort " + q("in") + " --out " + q(fit) + " --lambda -0.3 --fit " + fit);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const cv::Mat crop = read(p("crop/x.png")), full = read(p("full/x.png")), same = read(p("same/x.png"));
  EXPECT_EQ(same.size(), cv::Size(160, 120));
  EXPECT_GT(full.cols, 160);  // barrel undistortion spreads the image
  EXPECT_GT(full.cols, crop.cols);
  // crop has no empty (black) border pixels; full has empty corners.
  EXPECT_GT(cv::norm(crop.at<cv::Vec3b>(0, 0)), 0.0);
  EXPECT_EQ(cv::norm(full.at<cv::Vec3b>(0, 0)), 0.0);
  const auto j = sidecar("full");
  EXPECT_EQ(j.at("sizes").at(0).at("output_size").at(0), full.cols);
  EXPECT_GT(j.at("sizes").at(0).at("empty_pixels").get<int>(), 0);
}

TEST_F(CliUndistort, FromReportUsesTheSelectedModelAndTheChosenImage) {
  write_image(p("in/x.png"), synth::render_texture(320, 240, CV_8UC1, 6));
  nlohmann::json report = {
      {"report_version", 1},
      {"images", {{{"path", "a"}, {"width", 320}, {"height", 240}, {"center", {150.0, 120.0}}, {"scale", 160.0}},
                  {{"path", "b"}, {"width", 320}, {"height", 240}, {"center", {170.0, 110.0}}, {"scale", 160.0}}}},
      {"models", {{"F", {{"lambda", {-0.1, -0.15}}}}, {"H", {{"lambda", {-0.3, -0.35}}}}}},
      {"selected_model", "H"}};
  std::ofstream(p("r.json")) << report.dump();
  auto r = run_radmatch("undistort " + q("in") + " --out " + q("o2") + " --from " + q("r.json") + " --image 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto s = sidecar("o2").at("sizes").at(0);
  EXPECT_DOUBLE_EQ(s.at("lambda").get<double>(), -0.35);
  EXPECT_DOUBLE_EQ(s.at("center").at(0).get<double>(), 170.0);
  EXPECT_EQ(sidecar("o2").at("distortion").at("model"), "H");
  // Without selected_model: F.
  report.erase("selected_model");
  std::ofstream(p("r.json")) << report.dump();
  r = run_radmatch("undistort " + q("in") + " --out " + q("o1") + " --from " + q("r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  s = sidecar("o1").at("sizes").at(0);
  EXPECT_DOUBLE_EQ(s.at("lambda").get<double>(), -0.1);
  EXPECT_DOUBLE_EQ(s.at("center").at(0).get<double>(), 150.0);
  // An image of another size than the report's is reported, not warped with a wrong centre.
  write_image(p("in/other.png"), synth::render_texture(100, 80, CV_8UC1, 7));
  r = run_radmatch("undistort " + q("in") + " --out " + q("o3") + " --from " + q("r.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("other.png: size 100x80 differs"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(p("o3/x.png")));
  // A broken report is bad input.
  std::ofstream(p("bad.json")) << "{\"report_version\": 1, \"images\": [], \"models\": {}}";
  r = run_radmatch("undistort " + q("in") + " --out " + q("o4") + " --from " + q("bad.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos);
}

TEST_F(CliUndistort, ExportsOpenCVAndColmapCameras) {
  auto r = run_radmatch("undistort --lambda -0.15 --size 1000x750 --export-opencv " + q("cam.yml") + " --export-colmap " +
                        q("cameras.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::FileStorage fs(p("cam.yml"), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), 500.0);  // nominal focal = s
  EXPECT_DOUBLE_EQ(K.at<double>(0, 2), 499.5);
  ASSERT_EQ(D.cols, 8);  // the rational model by default
  // Barrel: the radial factor (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶) is below 1.
  const auto k = [&](int i) { return D.at<double>(0, i); };
  const double r2 = 0.25;
  EXPECT_LT((1 + r2 * (k(0) + r2 * (k(1) + r2 * k(4)))) / (1 + r2 * (k(5) + r2 * (k(6) + r2 * k(7)))), 1.0);
  EXPECT_EQ(static_cast<int>(fs["focal_is_nominal"]), 1);
  EXPECT_LT(static_cast<double>(fs["fit_rms_px"]), 0.01);
  EXPECT_NE(r.out.find("fit RMS"), std::string::npos) << r.out;
  const std::string colmap = read_text(p("cameras.txt"));
  EXPECT_NE(colmap.find("\n1 FULL_OPENCV 1000 750 500 500 500 375 "), std::string::npos) << colmap;
  // The polynomial forms on request.
  r = run_radmatch("undistort --lambda -0.15 --size 1000x750 --export-opencv " + q("poly.yml") + " --opencv-model polynomial " +
                   "--export-colmap " + q("radial.txt") + " --colmap-model RADIAL");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::FileStorage poly(p("poly.yml"), cv::FileStorage::READ);
  poly["distortion_coefficients"] >> D;
  EXPECT_EQ(D.cols, 5);
  EXPECT_NE(read_text(p("radial.txt")).find("\n1 RADIAL 1000 750 500 500 375 "), std::string::npos);
  // With a focal length, from the first input's size, OPENCV model.
  write_image(p("in/x.png"), synth::render_texture(400, 300, CV_8UC1, 8));
  r = run_radmatch("undistort " + q("in") + " --out " + q("o") + " --lambda -0.15 --focal 900 --export-opencv " + q("f.yml") +
                   " --export-colmap " + q("f.txt") + " --colmap-model OPENCV");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::FileStorage f2(p("f.yml"), cv::FileStorage::READ);
  f2["camera_matrix"] >> K;
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), 900.0);
  EXPECT_EQ(static_cast<int>(f2["image_width"]), 400);
  EXPECT_EQ(static_cast<int>(f2["focal_is_nominal"]), 0);
  EXPECT_NE(read_text(p("f.txt")).find("\n1 OPENCV 400 300 900 900 200 150 "), std::string::npos);
}

TEST_F(CliUndistort, RefusesBadUsage) {
  write_image(p("in/x.png"), synth::render_texture(64, 48, CV_8UC1, 9));
  EXPECT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("o")).exit_code, 2);  // no distortion
  EXPECT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("o") + " --lambda -0.1 --lambda-px 1e-6").exit_code, 2);
  EXPECT_EQ(run_radmatch("undistort " + q("in") + " --lambda -0.1").exit_code, 2);  // no --out
  EXPECT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("o") + " --lambda -0.1 --fit wide").exit_code, 2);
  EXPECT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("o") + " --lambda -0.1 --center 1000,1000").exit_code, 2);
  const auto r = run_radmatch("undistort " + q("empty") + " " + q("in/x.png") + " --out " + q("o") + " --lambda -0.1");
  EXPECT_EQ(r.exit_code, 2);  // a missing input is reported, the others are done
  EXPECT_NE(r.err.find("empty: no such file or folder"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(p("o/x.png")));
  // --fit full where the model is singular inside the image: one line naming the file.
  const auto s = run_radmatch("undistort " + q("in") + " --out " + q("s") + " --lambda -0.9 --fit full");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("x.png: --fit full"), std::string::npos) << s.err;
}

TEST_F(CliUndistort, NeverWritesOverAnInput) {
  write_image(p("in/x.png"), synth::render_texture(64, 48, CV_8UC1, 10));
  const std::string before = read_text(p("in/x.png"));
  auto r = run_radmatch("undistort " + q("in") + " --out " + q("in") + " --lambda -0.1 --overwrite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("would replace an input"), std::string::npos) << r.err;
  r = run_radmatch("undistort " + q("in/x.png") + " --out " + q("in/../in") + " --lambda -0.1 --overwrite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(read_text(p("in/x.png")), before);
  EXPECT_EQ(files_under(p("in")), std::vector<std::string>{"x.png"});
}

TEST_F(CliUndistort, JobsDoNotChangeTheOutputs) {
  for (int i = 0; i < 6; ++i) write_image(p("in/x" + std::to_string(i) + ".png"), synth::render_texture(90 + 10 * i, 70, CV_8UC3, 20 + i));
  ASSERT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("one") + " --lambda 0.2 --fit crop --jobs 1").exit_code, 0);
  ASSERT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("three") + " --lambda 0.2 --fit crop --jobs 3").exit_code, 0);
  for (int i = 0; i < 6; ++i) {
    const std::string name = "/x" + std::to_string(i) + ".png";
    EXPECT_EQ(read_text(p("one") + name), read_text(p("three") + name)) << name;
  }
  EXPECT_EQ(sidecar("three").at("sizes").size(), 6u);
}
