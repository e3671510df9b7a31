// `radmatch undistort --estimate`: λ from the folder itself. The folder holds rendered pairs of
// three scenes (one lens, λ = −0.3) one after the other, so that two of the five neighbouring
// pairs show different scenes and must be outvoted.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch::testing;

namespace {

class CliUndistortEstimate : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }

  // shot_K1.png, shot_K2.png for seeds 1..scenes, into photos/. mixed_sizes: scene 2 at 400x300,
  // the others at 480x360 (not one camera's frames: calibrate does not run, the pairs do).
  void render_folder(int scenes, bool mixed_sizes = false) {
    fs::create_directories(p("photos"));
    for (int k = 1; k <= scenes; ++k) {
      const std::string out = p("synth" + std::to_string(k));
      const std::string size = mixed_sizes && k == 2 ? "400x300" : "480x360";
      const RunResult r = run_radmatch("synth --render --scene general --lambda1 -0.3 --lambda2 -0.3 --size1 " + size +
                                       " --size2 " + size + " --seed " + std::to_string(k) + " --out '" + out + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      for (int i = 1; i <= 2; ++i)
        fs::copy_file(out + "/image" + std::to_string(i) + ".png",
                      p("photos/shot_" + std::to_string(k) + std::to_string(i) + ".png"));
    }
  }
  std::string dir_;
};

// One camera's folder of three scenes: calibrate's tracks cannot tell (three views per scene at
// most), its pooled neighbour pairs can: the two same-scene pairs each keep their F, the pairs
// across scenes (no model, or one whose own checks refuse its λ) stay out.
TEST_F(CliUndistortEstimate, PooledPairsCalibrateAFolderOfUnrelatedPairs) {
  render_folder(3);
  const RunResult r = run_radmatch("undistort --estimate '" + p("photos") + "' --out '" + p("out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("calibrate, pooled_pairs:"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  const auto& cal = j.at("distortion").at("calibrated");
  EXPECT_EQ(cal.at("method"), "pooled_pairs");
  const double lambda = cal.at("lambda").get<double>();
  EXPECT_NEAR(lambda, -0.3, 0.01);
  EXPECT_LE(std::abs(lambda + 0.3), 3.0 * cal.at("lambda_sigma").get<double>());
  EXPECT_DOUBLE_EQ(j.at("distortion").at("lambda").get<double>(), lambda);  // what the warp used
  EXPECT_FALSE(j.at("distortion").contains("estimated"));
}

TEST_F(CliUndistortEstimate, RecoversTheLambdaOfTheFolderAndRecordsIt) {
  render_folder(3, true);
  const RunResult r = run_radmatch("undistort --estimate '" + p("photos") + "' --out '" + p("out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("estimated lambda"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  const auto& est = j.at("distortion").at("estimated");
  const double lambda = est.at("lambda").get<double>();
  EXPECT_NEAR(lambda, -0.3, 0.03);
  EXPECT_DOUBLE_EQ(j.at("distortion").at("lambda").get<double>(), lambda);  // what the warp used
  EXPECT_EQ(est.at("pairs_tried").get<int>(), 5);
  EXPECT_GE(est.at("pairs_agreeing").get<int>(), 3);  // the three same-scene pairs
  EXPECT_GE(est.at("spread").get<double>(), 0.0);
  EXPECT_LT(est.at("spread").get<double>(), 0.03);
  EXPECT_EQ(est.at("pairs").size(), 5u);
  // Pair 2 shows scenes 1 and 2 (no common view); pair 1 a scene seen twice.
  const auto& cross = est.at("pairs").at(1);
  EXPECT_NE(cross.at("images").at(0).get<std::string>().find("shot_12.png"), std::string::npos);
  EXPECT_NE(cross.at("images").at(1).get<std::string>().find("shot_21.png"), std::string::npos);
  const auto& same = est.at("pairs").at(0);
  ASSERT_FALSE(same.at("lambda").is_null());
  EXPECT_NEAR(same.at("lambda").get<double>(), -0.3, 0.03);
  EXPECT_NEAR(j.at("sizes").at(0).at("lambda").get<double>(), lambda, 1e-12);
  EXPECT_EQ(j.at("done").get<int>(), 6);
}

TEST_F(CliUndistortEstimate, PairLimitAndRefusedUsage) {
  render_folder(2);
  // Three neighbouring pairs: two of one scene each, one across the scenes.
  RunResult r = run_radmatch("undistort --estimate --estimate-pairs 3 '" + p("photos") + "' --out '" + p("out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  EXPECT_EQ(j.at("distortion").at("estimated").at("pairs_tried").get<int>(), 3);
  EXPECT_NEAR(j.at("distortion").at("lambda").get<double>(), -0.3, 0.03);
  EXPECT_GT(j.at("distortion").at("estimated").at("sigma").get<double>(), 0.0);
  // One pair alone is no consensus: exit 1, nothing written.
  r = run_radmatch("undistort --estimate --estimate-pairs 1 '" + p("photos") + "' --out '" + p("out1") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no consensus"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(p("out1")));

  r = run_radmatch("undistort --estimate --lambda -0.2 '" + p("photos") + "' --out '" + p("out2") + "'");
  EXPECT_EQ(r.exit_code, 2);
  r = run_radmatch("undistort --estimate '" + p("photos/shot_11.png") + "' --out '" + p("out3") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("at least two"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(p("out3")));
  r = run_radmatch("distort --estimate '" + p("photos") + "' --out '" + p("out4") + "'");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
