// `radmatch synth` end to end (issue 2's acceptance): the files it writes reproduce every
// correspondence to 1e-9, checked here from the files alone with the conventions of docs/conventions.md.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::read_text;
using radmatch::testing::run_radmatch;

namespace {

Eigen::Matrix3d matrix(const nlohmann::json& j) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = j.at(r).at(c).get<double>();
  return M;
}

// The homogeneous undistorted point of a pixel, from the image's entry in truth.json.
Eigen::Vector3d lifted(double x, double y, const nlohmann::json& image) {
  const int w = image.at("width"), h = image.at("height");
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0, s = std::max(w, h) / 2.0;
  EXPECT_DOUBLE_EQ(image.at("center").at(0).get<double>(), cx);
  EXPECT_DOUBLE_EQ(image.at("scale").get<double>(), s);
  const double xn = (x - cx) / s, yn = (y - cy) / s, lambda = image.at("lambda");
  return {xn, yn, 1.0 + lambda * (xn * xn + yn * yn)};
}

}  // namespace

TEST(CliSynth, PlaneSceneReproducesEveryCorrespondence) {
  const std::string dir = make_temp_dir();
  const auto r = run_radmatch("synth --scene plane --lambda1 -0.2 --lambda2 -0.4 --noise 0 --outliers 0 --n 200 --seed 1 --out '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = nlohmann::json::parse(read_text(dir + "/truth.json"));
  const Eigen::Matrix3d H = matrix(truth.at("H")), F = matrix(truth.at("F"));
  const auto& im1 = truth.at("images").at(0);
  const auto& im2 = truth.at("images").at(1);
  std::istringstream lines(read_text(dir + "/matches.txt"));
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double x1, y1, x2, y2;
    int inlier;
    ASSERT_TRUE(in >> x1 >> y1 >> x2 >> y2 >> inlier);
    EXPECT_EQ(inlier, 1);
    const Eigen::Vector3d p1 = lifted(x1, y1, im1), p2 = lifted(x2, y2, im2);
    const Eigen::Vector3d q = H * p1;
    EXPECT_LT((q.head<2>() / q.z() - p2.head<2>() / p2.z()).norm(), 1e-9);
    EXPECT_LT(std::abs(p2.normalized().dot(F * p1.normalized())), 1e-9);
    ++count;
  }
  EXPECT_EQ(count, 200);
  std::filesystem::remove_all(dir);
}

// `--scene static --render`: the truth records the sub-pixel motion, and every rendered true
// correspondence moves by no more than it.
TEST(CliSynth, StaticSceneRendersWithSubPixelMotion) {
  const std::string dir = make_temp_dir();
  const auto r = run_radmatch("synth --scene static --render --size1 200x150 --size2 200x150 --lambda1 -0.3 "
                              "--lambda2 -0.3 --supersample 1 --n 100 --seed 4 --out '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/image1.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/image2.png"));
  const auto truth = nlohmann::json::parse(read_text(dir + "/truth.json"));
  EXPECT_EQ(truth.at("scene"), "static");
  EXPECT_TRUE(truth.at("H").is_null());
  EXPECT_TRUE(truth.at("F").is_array());
  const double bound = truth.at("max_motion_px");
  EXPECT_GE(bound, 0.1 - 1e-6);
  EXPECT_LE(bound, 0.9 + 1e-6);
  std::istringstream lines(read_text(dir + "/matches.txt"));
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double x1, y1, x2, y2;
    ASSERT_TRUE(in >> x1 >> y1 >> x2 >> y2);
    EXPECT_LE(std::hypot(x2 - x1, y2 - y1), bound * (1.0 + 1e-3));
    ++count;
  }
  EXPECT_EQ(count, 100);
  std::filesystem::remove_all(dir);
}

TEST(CliSynth, BadArgumentsExitTwoWithOneLine) {
  for (const char* args : {"synth --scene cube --out /tmp/x", "synth --size1 12 --out /tmp/x", "synth",
                           "synth --outliers 2 --out /tmp/x", "frobnicate", ""}) {
    const auto r = run_radmatch(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

TEST(CliSynth, UnwritableOutputExitsThree) {
  const auto r = run_radmatch("synth --out /proc/radmatch-no-such/dir");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("/proc/radmatch-no-such/dir"), std::string::npos) << r.err;
}

TEST(CliSynth, VersionAndHelp) {
  const auto v = run_radmatch("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out, std::string(RADMATCH_VERSION) + "\n");
  const auto h = run_radmatch("--help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("synth"), std::string::npos);
}
