// Every numeric option is checked: NaN, infinities, out-of-range and overflowing values exit 2
// with one line naming the option, before any work; so does an unknown command.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;

namespace {

class CliOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    std::ofstream f(path("m.txt"));
    for (int i = 0; i < 30; ++i) f << 10 + 7 * i << " " << 20 + 5 * (i % 9) << " " << 12 + 7 * i << " " << 21 + 5 * (i % 9) << "\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string estimate(const std::string& extra) const {
    return "estimate " + shell_quote(path("m.txt")) + " --size1 400x300 --size2 400x300 " + extra;
  }
  static void expect_bad(const std::string& args, const std::string& named) {
    const auto r = run_radmatch(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  std::string dir_;
};

TEST_F(CliOptions, NonFiniteAndOutOfRangeNumbersAreBadUsage) {
  for (const char* v : {"nan", "inf", "-1", "0"}) expect_bad(estimate(std::string("--threshold ") + v), "--threshold");
  for (const char* v : {"nan", "1", "2"}) expect_bad(estimate(std::string("--confidence ") + v), "--confidence");
  expect_bad(estimate("--seed -1"), "--seed");
  expect_bad(estimate("--center1 nan,nan"), "--center");
  expect_bad(estimate("--lambda-range -inf,1"), "--lambda-range");
  expect_bad("estimate " + shell_quote(path("m.txt")) + " --size1 9999999999x240 --size2 400x300", "--size1");
  expect_bad("estimate " + shell_quote(path("m.txt")) + " --size1 -400x300 --size2 400x300", "--size1");
  const std::string pair = "pair " + shell_quote(path("a.png")) + " " + shell_quote(path("b.png"));
  expect_bad(pair + " --ncc-threshold nan", "--ncc-threshold");
  expect_bad(pair + " --ratio nan", "--ratio");
  expect_bad("rank " + shell_quote(path("a.png")) + " " + shell_quote(path("b.png")) + " --f-threshold nan",
             "--f-threshold");
  for (const char* v : {"nan", "inf", "1e9"})
    expect_bad("undistort " + shell_quote(path("a.png")) + " --out " + shell_quote(path("out")) + " --lambda " + v,
               "--lambda");
  EXPECT_FALSE(std::filesystem::exists(path("out")));
  expect_bad("synth --noise nan --out " + shell_quote(path("s")), "--noise");
  expect_bad("synth --render --size1 60000x60000 --out " + shell_quote(path("s")), "--size1");
  EXPECT_FALSE(std::filesystem::exists(path("s")));
}

TEST_F(CliOptions, AReportWithANonsenseScaleIsRefused) {
  {
    std::ofstream f(path("r.json"));
    f << R"({"report_version":1,"images":[{"width":400,"height":300,"center":[199.5,149.5],"scale":0}],)"
      << R"("models":{"F":{"lambda":[-0.1,-0.1]}},"selected_model":"F"})";
  }
  expect_bad("undistort " + shell_quote(path("a.png")) + " --out " + shell_quote(path("out")) + " --from " +
                 shell_quote(path("r.json")),
             "r.json: invalid distortion");
}

TEST_F(CliOptions, AnUnknownCommandIsNamed) { expect_bad("nosuchcommand x y", "'nosuchcommand'"); }

}  // namespace
