// `radmatch calibrate --board` and `radmatch undistort --estimate --board` on a folder of rendered
// chessboard photos (a division-model lens, λ −0.3): λ within 0.01, determined, the report's
// pooled record; a board size that is not the board's gives no calibration (exit 1) and writes
// nothing; a malformed size is exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/board_views.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch::testing;

namespace {

constexpr double kLambda = -0.3;

class CliCalibrateBoard : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    fs::create_directories(p("boards"));
    int k = 0;
    for (const Eigen::Matrix3d& pose : board_poses())
      write_image(p("boards/view" + std::to_string(k++) + ".png"), render_board_view(kLambda, pose));
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

}  // namespace

TEST_F(CliCalibrateBoard, CalibratesFromTheBoardsCorners) {
  const RunResult r = run_radmatch("calibrate '" + p("boards") + "' --board 9x6 --json '" + p("lens.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("lambda determined"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_text(p("lens.json")));
  int boards = 0;  // the views where the whole board was found: all corners or none
  for (const auto& v : j.at("views")) {
    const int n = v.at("board_corners").get<int>();
    EXPECT_TRUE(n == 0 || n == 54) << n;
    boards += n == 54 ? 1 : 0;
  }
  EXPECT_GE(boards, 7);
  EXPECT_NE(r.out.find("board found in " + std::to_string(boards) + " of 8 views"), std::string::npos) << r.out;
  EXPECT_EQ(j.at("method"), "board");
  EXPECT_TRUE(j.at("lambda_determined").get<bool>());
  const double lambda = j.at("lambda").get<double>(), sigma = j.at("lambda_sigma").get<double>();
  EXPECT_NEAR(lambda, kLambda, 0.01);
  EXPECT_LE(std::abs(lambda - kLambda), 3.0 * sigma);
  const auto& pooled = j.at("pooled");
  EXPECT_EQ(pooled.at("pairs_used").get<int>(), boards);
  EXPECT_EQ(pooled.at("correspondences").get<int>(), boards * 54);
  ASSERT_EQ(pooled.at("pairs").size(), static_cast<size_t>(boards));
  for (const auto& pair : pooled.at("pairs")) {
    EXPECT_EQ(pair.at("views").at(0).get<int>(), -1);  // the board's plane
    EXPECT_EQ(pair.at("model"), "H");
    EXPECT_TRUE(pair.at("used").get<bool>());
  }
  EXPECT_FALSE(j.at("pooled").at("scatter_ratio").is_null());
}

TEST_F(CliCalibrateBoard, UndistortEstimatesFromTheBoard) {
  const RunResult r = run_radmatch("undistort '" + p("boards") + "' --estimate --board 9x6 --out '" + p("out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("estimated lambda"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("board: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" of 8 views pooled"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  EXPECT_NEAR(j.at("distortion").at("lambda").get<double>(), kLambda, 0.01);
  EXPECT_EQ(files_under(p("out")).size(), 9u);  // 8 images and the sidecar
}

TEST_F(CliCalibrateBoard, AWrongBoardGivesNoCalibrationAndWritesNothing) {
  // A 12 × 8 board is larger than the one in the views: neither detector finds it.
  const RunResult r = run_radmatch("calibrate '" + p("boards") + "' --board 12x8 --json '" + p("lens.json") +
                                   "' --export-opencv '" + p("lens.yml") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("board found in 0 of 8 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no calibration"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(p("lens.yml")));
  const auto j = nlohmann::json::parse(read_text(p("lens.json")));  // the report says why
  EXPECT_FALSE(j.at("found").get<bool>());

  const RunResult u = run_radmatch("undistort '" + p("boards") + "' --estimate --board 12x8 --out '" + p("out") + "'");
  EXPECT_EQ(u.exit_code, 1) << u.out << u.err;
  EXPECT_NE(u.err.find("cannot tell"), std::string::npos) << u.err;
  EXPECT_FALSE(fs::exists(p("out")) && !files_under(p("out")).empty());
}

TEST_F(CliCalibrateBoard, MalformedBoardSizesAreBadUsage) {
  for (const char* bad : {"9", "9x1", "nine", "9x6x3"}) {
    const RunResult r = run_radmatch("calibrate '" + p("boards") + "' --board " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("board"), std::string::npos) << r.err;
  }
  // --board belongs to --estimate.
  const RunResult r = run_radmatch("undistort '" + p("boards") + "' --lambda -0.3 --board 9x6 --out '" + p("out") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}
