// `radmatch features`: the front end's features of a folder into a feature cache, as a step of
// its own; `rank` with the same cache then reads every feature set and detects nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch::testing;

TEST(CliFeatures, FillsTheCacheThatRankThenReadsInsteadOfDetecting) {
  const std::string dir = make_temp_dir();
  auto q = [&](const std::string& name) { return shell_quote(dir + "/" + name); };
  fs::create_directories(dir + "/photos");
  for (int k = 1; k <= 2; ++k) {
    std::string args = "synth --render --scene general --lambda1 -0.2 --lambda2 -0.2 --size1 400x300 --size2 400x300";
    args += " --seed ";
    args += std::to_string(k);
    args += " --out ";
    std::string scene = "s";  // (not "s" + std::to_string(k): a -Wrestrict false positive of GCC 12)
    scene += std::to_string(k);
    args += q(scene);
    const RunResult r = run_radmatch(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int i = 1; i <= 2; ++i)
      fs::copy_file(dir + "/s" + std::to_string(k) + "/image" + std::to_string(i) + ".png",
                    dir + "/photos/v" + std::to_string(k) + std::to_string(i) + ".png");
  }
  RunResult r = run_radmatch("features " + q("photos") + " --cache " + q("cache") + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 images, 8 feature sets computed, 0 already in the cache"), std::string::npos) << r.out;
  r = run_radmatch("features " + q("photos") + " --cache " + q("cache"));
  EXPECT_NE(r.out.find("0 feature sets computed, 8 already in the cache"), std::string::npos) << r.out;
  // rank with the cache: both feature kinds of all four images come from it.
  r = run_radmatch("rank " + q("photos") + " --cache " + q("cache") + " --timing");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(8 sets read from the disk cache)"), std::string::npos) << r.err;
  // Other options, other features: a different --max-points is a miss.
  r = run_radmatch("features " + q("photos") + " --cache " + q("cache") + " --matcher ncc --max-points 500");
  EXPECT_NE(r.out.find("4 feature sets computed, 0 already"), std::string::npos) << r.out;

  // A file that is not an image: one line naming it, exit 2, the others still stored.
  std::ofstream(dir + "/photos/broken.png") << "not a png";
  r = run_radmatch("features " + q("photos") + " --cache " + q("cache2"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.png"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("8 feature sets computed"), std::string::npos) << r.out;
  // A cache folder that cannot be made: exit 3.
  std::ofstream(dir + "/plainfile") << "x";
  r = run_radmatch("features " + q("photos/v11.png") + " --cache " + q("plainfile"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  fs::remove_all(dir);
}
