// A camera's principal point from its calibration file (imaging/camera_calibration.h) and
// `--center1/--center2/--center FILE`: the same estimate as the numbers given as X,Y, a refusal
// naming the image for a calibration of another size, one line naming the file for a file it
// cannot read.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "imaging/camera_calibration.h"
#include "io/errors.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;

namespace {

class CameraCalibrationFiles : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(p(name)) << text;
    return p(name);
  }
  std::string dir_;
};

}  // namespace

TEST_F(CameraCalibrationFiles, OpenCvCameraMatrix) {
  for (const char* ext : {".yml", ".xml", ".json"}) {
    const std::string path = p(std::string("cam") + ext);
    {
      cv::FileStorage fs(path, cv::FileStorage::WRITE);
      fs << "image_width" << 752 << "image_height" << 480;
      fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 458.6, 0, 367.2, 0, 457.3, 248.4, 0, 0, 1);
      fs << "distortion_coefficients" << (cv::Mat_<double>(1, 4) << -0.28, 0.07, 0, 0);
    }
    const imaging::CameraCalibration c = imaging::read_camera_calibration(path);
    EXPECT_EQ(c.format, "opencv") << ext;
    EXPECT_DOUBLE_EQ(c.principal_point.x(), 367.2) << ext;
    EXPECT_DOUBLE_EQ(c.principal_point.y(), 248.4) << ext;
    ASSERT_TRUE(c.size) << ext;
    EXPECT_EQ((*c.size)[0], 752);
    EXPECT_EQ((*c.size)[1], 480);
  }
}

TEST_F(CameraCalibrationFiles, KalibrSensorYaml) {
  const std::string path = write("sensor.yaml",
                                 "%YAML:1.0\n# General sensor definitions.\ncamera_id: left_cam\nrate_hz: 20\n"
                                 "resolution: [752, 480]\ncamera_model: pinhole\n"
                                 "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n"
                                 "distortion_model: radial-tangential\n"
                                 "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
  const imaging::CameraCalibration c = imaging::read_camera_calibration(path);
  EXPECT_EQ(c.format, "kalibr");
  EXPECT_DOUBLE_EQ(c.principal_point.x(), 367.215);
  EXPECT_DOUBLE_EQ(c.principal_point.y(), 248.375);
  ASSERT_TRUE(c.size);
  EXPECT_EQ((*c.size)[0], 752);
}

TEST_F(CameraCalibrationFiles, ColmapCamerasTxtOfEachModelFamily) {
  // COLMAP's (0.5, 0.5) is OpenCV's (0, 0): cx 320.5 is pixel column 320.
  const std::pair<const char*, const char*> models[] = {
      {"SIMPLE_PINHOLE", "500 320.5 240.5"},          {"PINHOLE", "500 501 320.5 240.5"},
      {"SIMPLE_RADIAL", "500 320.5 240.5 -0.1"},      {"RADIAL", "500 320.5 240.5 -0.1 0.01"},
      {"OPENCV", "500 501 320.5 240.5 -0.1 0.01 0 0"}, {"RADIAL_FISHEYE", "500 320.5 240.5 0.1 0.01"},
      {"OPENCV_FISHEYE", "500 501 320.5 240.5 0.1 0.01 0 0"}};
  for (const auto& [model, params] : models) {
    const std::string path = write("cameras.txt", std::string("# Camera list with one line of data per camera:\n") +
                                                      "1 " + model + " 640 480 " + params + "\n");
    const imaging::CameraCalibration c = imaging::read_camera_calibration(path);
    EXPECT_EQ(c.format, "colmap") << model;
    EXPECT_DOUBLE_EQ(c.principal_point.x(), 320.0) << model;
    EXPECT_DOUBLE_EQ(c.principal_point.y(), 240.0) << model;
    ASSERT_TRUE(c.size) << model;
    EXPECT_EQ((*c.size)[0], 640) << model;
  }
}

TEST_F(CameraCalibrationFiles, RefusalsNameTheFile) {
  const std::string two = write("two.txt", "1 PINHOLE 640 480 500 500 320 240\n2 PINHOLE 640 480 500 500 321 241\n");
  const std::string none = write("none.yml", "%YAML:1.0\nfoo: 1\n");
  const std::string garbage = write("garbage.txt", "this is not a calibration\n");
  const std::string short_params = write("short.txt", "1 PINHOLE 640 480 500 500\n");
  for (const std::string& path : {two, none, garbage, short_params, p("missing.yml")}) {
    try {
      imaging::read_camera_calibration(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST_F(CameraCalibrationFiles, CliCentresFromFilesEqualTheNumbers) {
  render_scene_pair(synth::SceneType::General, 3, p("a.png"), p("b.png"));  // 400x300
  {
    cv::FileStorage fs(p("cam1.yml"), cv::FileStorage::WRITE);
    fs << "image_width" << 400 << "image_height" << 300;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 300, 0, 205.5, 0, 300, 146.25, 0, 0, 1);
  }
  write("cam2.txt", "1 SIMPLE_RADIAL 400 300 300 196.5 153.5 -0.1\n");
  const std::string base = "pair '" + p("a.png") + "' '" + p("b.png") + "' --seed 2 --model F --json - ";
  const RunResult numbers = run_radmatch(base + "--center1 205.5,146.25 --center2 196,153");
  const RunResult files = run_radmatch(base + "--center1 '" + p("cam1.yml") + "' --center2 '" + p("cam2.txt") + "'");
  ASSERT_EQ(numbers.exit_code, 0) << numbers.err;
  ASSERT_EQ(files.exit_code, 0) << files.err;
  const auto jn = nlohmann::json::parse(numbers.out), jf = nlohmann::json::parse(files.out);
  EXPECT_EQ(jf.at("images"), jn.at("images"));  // the same centres in the report
  EXPECT_EQ(jf.at("models").at("F").at("lambda"), jn.at("models").at("F").at("lambda"));

  // A calibration of another size: exit 2 naming the image and the size.
  write("other.txt", "1 PINHOLE 752 480 458 457 367 248\n");
  const RunResult wrong = run_radmatch(base + "--center1 '" + p("other.txt") + "'");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("a.png"), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("752x480"), std::string::npos) << wrong.err;
  // Neither X,Y nor a readable calibration: exit 2 naming the option.
  const RunResult bad = run_radmatch(base + "--center2 '" + p("a.png") + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--center2"), std::string::npos) << bad.err;

  // rank --center FILE: one camera's centre for every image; a calibration of another size fails
  // the pair, saying why.
  const RunResult ranked = run_radmatch("rank '" + p("a.png") + "' '" + p("b.png") + "' --min-inliers 10 --center '" +
                                        p("cam1.yml") + "'");
  EXPECT_EQ(ranked.exit_code, 0) << ranked.err;
  const RunResult refused = run_radmatch("rank '" + p("a.png") + "' '" + p("b.png") + "' --min-inliers 10 --center '" +
                                         p("other.txt") + "'");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("752x480"), std::string::npos) << refused.err;

  // undistort --center FILE: the same pixels as the numbers.
  ASSERT_EQ(run_radmatch("undistort '" + p("a.png") + "' --lambda -0.2 --center 205.5,146.25 --out '" + p("n") + "'").exit_code, 0);
  ASSERT_EQ(run_radmatch("undistort '" + p("a.png") + "' --lambda -0.2 --center '" + p("cam1.yml") + "' --out '" + p("f") + "'").exit_code, 0);
  EXPECT_EQ(read_text(p("n/a.png")), read_text(p("f/a.png")));
  EXPECT_EQ(run_radmatch("undistort '" + p("a.png") + "' --lambda -0.2 --center '" + p("other.txt") + "' --out '" + p("o") + "'").exit_code, 2);
}
