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

// Every integer option takes decimal integers in its range only: a value past a 64-bit type
// (--seed 99999999999999999999 was a seed), a hex or exponent spelling, are exit 2 naming it.
TEST_F(CliOptions, OutOfRangeIntegersAreRefusedForEveryIntegerOption) {
  const std::string a = shell_quote(path("a.png")), b = shell_quote(path("b.png")), out = shell_quote(path("out"));
  const std::string estimate_args = "estimate " + shell_quote(path("m.txt")) + " --size1 400x300 --size2 400x300";
  const std::string options[][2] = {
      {estimate_args, "--max-iterations"}, {estimate_args, "--seed"}, {estimate_args, "--score-column"},
      {"pair " + a + " " + b, "--patch-radius"}, {"pair " + a + " " + b, "--candidates"},
      {"pair " + a + " " + b, "--max-points"}, {"pair " + a + " " + b, "--max-features"},
      {"pair " + a + " " + b, "--min-verified"}, {"pair " + a + " " + b, "--max-iterations"},
      {"pair " + a + " " + b, "--seed"}, {"rank " + a + " " + b, "--window"}, {"rank " + a + " " + b, "--shortlist"},
      {"rank " + a + " " + b, "--shortlist-words"}, {"rank " + a + " " + b, "--min-inliers"},
      {"rank " + a + " " + b, "--top"}, {"rank " + a + " " + b, "--jobs"}, {"rank " + a + " " + b, "--max-iterations"},
      {"rank " + a + " " + b, "--seed"}, {"rank " + a + " " + b, "--max-points"}, {"features " + a, "--jobs"},
      {"features " + a, "--max-features"}, {"undistort " + a + " --out " + out + " --from " + a, "--image"},
      {"undistort " + a + " --out " + out + " --lambda -0.1", "--quality"},
      {"undistort " + a + " --out " + out + " --lambda -0.1", "--png-compression"},
      {"undistort " + a + " --out " + out + " --lambda -0.1", "--jobs"},
      {"undistort " + a + " --out " + out + " --estimate", "--estimate-pairs"},
      {"distort " + a + " --out " + out + " --lambda -0.1", "--quality"},
      {"synth --out " + shell_quote(path("s")), "--n"}, {"synth --out " + shell_quote(path("s")), "--seed"},
      {"synth --render --image-format jpg --out " + shell_quote(path("s")), "--jpeg-quality"},
      {"synth --render --out " + shell_quote(path("s")), "--supersample"},
      {"synth --out " + shell_quote(path("s")), "--collection"},
      {"synth --collection 4 --out " + shell_quote(path("s")), "--scenes"},
  };
  for (const auto& [command, flag] : options)
    for (const char* v : {"99999999999999999999", "18446744073709551616", "0x10", "1e3"})
      expect_bad(command + " " + flag + " " + v, flag);
  EXPECT_FALSE(std::filesystem::exists(path("out")));
  EXPECT_FALSE(std::filesystem::exists(path("s")));
  // The whole range of a seed is taken; a leading 0 (octal to CLI11: 010 was 8) is refused.
  EXPECT_NE(run_radmatch(estimate("--seed 18446744073709551615")).exit_code, 2);
  EXPECT_NE(run_radmatch(estimate("--seed 0")).exit_code, 2);
  expect_bad(estimate("--seed 010"), "--seed");
  expect_bad(estimate("--max-iterations 010"), "--max-iterations");
}

// A refusal names the option or file it is about: --center1, --center2 and undistort's
// --center by their own names (once "--center", or nothing when no λ was given); a λ out of its
// range names the image it was given for, and the option.
TEST_F(CliOptions, RefusalsNameTheirOptionAndFile) {
  expect_bad(estimate("--center1 nan"), "--center1");
  expect_bad(estimate("--center2 1,nan"), "--center2");
  const std::string undistort = "undistort " + shell_quote(path("a.png")) + " --out " + shell_quote(path("out"));
  expect_bad(undistort + " --center nan", "--center");
  expect_bad(undistort + " --lambda -0.1 --center inf,3", "--center");
  for (const char* flag : {"--lambda 1e9", "--lambda -11", "--lambda-px 2"}) {
    expect_bad(undistort + " " + flag, path("a.png"));
    expect_bad(undistort + " " + flag, std::string(flag).substr(0, std::string(flag).find(' ')));
  }
  EXPECT_FALSE(std::filesystem::exists(path("out")));
}

// undistort --from: a report whose image frame cannot be an image's (radmatch's scale is
// max(W, H)/2, its centre within the pixel area) is refused naming the report and the field; it
// was once taken, its λ converted by the wrong scale.
TEST_F(CliOptions, AReportWhoseFrameCannotBelongToTheImageIsRefused) {
  const std::pair<std::string, std::string> frames[] = {
      {R"("center":[199.5,149.5],"scale":5)", "\"scale\" 5"},
      {R"("center":[199.5,149.5],"scale":1e300)", "\"scale\""},
      {R"("center":[1000,149.5],"scale":200)", "\"center\" (1000, 149.5)"},
      {R"("center":[199.5,-3],"scale":200)", "\"center\""},
  };
  for (const auto& [frame, field] : frames) {
    {
      std::ofstream f(path("r.json"));
      f << R"({"report_version":1,"images":[{"width":400,"height":300,)" << frame << "}],"
        << R"("models":{"F":{"lambda":[-0.1,-0.1]}},"selected_model":"F"})";
    }
    const std::string args = "undistort " + shell_quote(path("a.png")) + " --out " + shell_quote(path("out")) +
                             " --from " + shell_quote(path("r.json"));
    expect_bad(args, path("r.json") + ": image 1's " + field);
  }
  EXPECT_FALSE(std::filesystem::exists(path("out")));
}

TEST_F(CliOptions, AnUnknownCommandIsNamed) { expect_bad("nosuchcommand x y", "'nosuchcommand'"); }

}  // namespace
