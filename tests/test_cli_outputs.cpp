// No output of any command may replace one of its inputs, in any spelling: every such call
// exits 2 naming the output, and the input keeps its bytes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/rendered_scenes.h"
#include "support/run.h"

using radmatch::testing::read_text;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;

namespace {

class CliOutputs : public radmatch::testing::RenderedScenes {
 protected:
  // Runs `radmatch ARGS`, which must refuse with exit 2 and a line naming "would overwrite",
  // and leave `input` as it was.
  static void expect_refused(const std::string& args, const std::string& input) {
    const std::string before = read_text(input);
    const auto r = run_radmatch(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("would overwrite an input"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(input), before) << input << " was changed by: " << args;
  }
  static std::string q(const std::string& name) { return shell_quote(path(name)); }
};

TEST_F(CliOutputs, EstimateReportNeverReplacesTheMatchesFileOrAnImage) {
  {
    std::ofstream f(path("m.txt"));
    for (int i = 0; i < 20; ++i) f << 10 + 7 * i << " " << 20 + 5 * i << " " << 12 + 7 * i << " " << 21 + 5 * i << "\n";
  }
  expect_refused("estimate " + q("m.txt") + " --size1 400x300 --size2 400x300 --json " + q("m.txt"), path("m.txt"));
  // Another spelling of the same file.
  expect_refused("estimate " + q("m.txt") + " --size1 400x300 --size2 400x300 --json " +
                     shell_quote(path("") + "./m.txt"),
                 path("m.txt"));
  expect_refused("estimate " + q("m.txt") + " --image1 " + q("g1.png") + " --size2 400x300 --json " + q("g1.png"),
                 path("g1.png"));
  expect_refused("estimate " + q("m.txt") + " --size1 400x300 --image2 " + q("g2.png") + " --json " + q("g2.png"),
                 path("g2.png"));
}

TEST_F(CliOutputs, RankReportNeverReplacesThePairsFile) {
  {
    std::ofstream f(path("pairs.txt"));
    f << path("g1.png") << " " << path("g2.png") << "\n";
  }
  expect_refused("rank --pairs " + q("pairs.txt") + " --json " + q("pairs.txt"), path("pairs.txt"));
  // A hard link of the pairs file is the same file.
  std::filesystem::create_hard_link(path("pairs.txt"), path("pairs-link.txt"));
  expect_refused("rank --pairs " + q("pairs.txt") + " --json " + q("pairs-link.txt"), path("pairs.txt"));
}

TEST_F(CliOutputs, PairUndistortNeverReplacesEitherImage) {
  // Image 1's undistorted output would be D/g_undistorted.png, which is image 2 here.
  const std::string d = path("crossed");
  std::filesystem::create_directories(d);
  std::filesystem::copy_file(path("g1.png"), d + "/g.png");
  std::filesystem::copy_file(path("g2.png"), d + "/g_undistorted.png");
  expect_refused("pair " + shell_quote(d + "/g.png") + " " + shell_quote(d + "/g_undistorted.png") + " --undistort " +
                     shell_quote(d),
                 d + "/g_undistorted.png");
  // Refused before any work: nothing else was written.
  EXPECT_FALSE(std::filesystem::exists(d + "/g_undistorted_undistorted.png"));
}

TEST_F(CliOutputs, UndistortRecordNeverReplacesItsReport) {
  // The report the distortion comes from sits in the output folder under the record's name.
  const std::string out = path("rec");
  std::filesystem::create_directories(out);
  {
    std::ofstream f(out + "/radmatch-undistort.json");
    f << R"({"report_version":1,"images":[{"width":400,"height":300,"center":[199.5,149.5],"scale":200}],)"
      << R"("models":{"F":{"lambda":[-0.1,-0.1]}},"selected_model":"F"})";
  }
  expect_refused("undistort " + q("g1.png") + " --from " + shell_quote(out + "/radmatch-undistort.json") + " --out " +
                     shell_quote(out),
                 out + "/radmatch-undistort.json");
}

}  // namespace
