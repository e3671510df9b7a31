// `radmatch rank --shortlist K` and `radmatch synth --collection N` end to end: the collection's
// files, option validation, the shortlist written as a pairs file and ranked with --pairs,
// --window's union, and shards of a shortlisted ranking merging into the single run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/run.h"

using radmatch::testing::read_text;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;

namespace {

// Twelve views of two rooms, 320x240, rendered once for the suite by `radmatch synth`.
class CliShortlist : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(radmatch::testing::make_temp_dir());
    synth_ = new radmatch::testing::RunResult(run_radmatch("synth --collection 12 --scenes 2 --supersample 1 --seed 4 --out " +
                                                           shell_quote(*dir_ + "/views")));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete synth_;
  }
  void SetUp() override { ASSERT_EQ(synth_->exit_code, 0) << synth_->err; }
  static std::string path(const std::string& name) { return *dir_ + "/" + name; }
  static std::string views() { return shell_quote(path("views")); }
  // The pairs of a TSV ranking, as "image1 image2".
  static std::set<std::string> pairs_of(const std::string& tsv) {
    std::set<std::string> out;
    std::stringstream ss(tsv);
    for (std::string line; std::getline(ss, line);) {
      const size_t b = line.rfind('\t'), a = line.rfind('\t', b - 1);
      out.insert(line.substr(a + 1, b - a - 1) + " " + line.substr(b + 1));
    }
    return out;
  }
  static std::string* dir_;
  static radmatch::testing::RunResult* synth_;
};
std::string* CliShortlist::dir_ = nullptr;
radmatch::testing::RunResult* CliShortlist::synth_ = nullptr;

TEST_F(CliShortlist, CollectionHasItsImagesAndTruth) {
  int images = 0;
  for (const auto& e : std::filesystem::directory_iterator(path("views"))) images += e.path().extension() == ".png";
  EXPECT_EQ(images, 12);
  std::ifstream f(path("views/truth.json"));
  const auto truth = nlohmann::json::parse(f);
  EXPECT_EQ(truth.at("views").size(), 12u);
  EXPECT_EQ(truth.at("camera").at("width"), 320);
  EXPECT_EQ(truth.at("views")[6].at("image"), "s01_v000.png");
  EXPECT_FALSE(truth.at("pairs").empty());
  // Collection options only with --collection, pair options not with it: exit 2.
  EXPECT_EQ(run_radmatch("synth --scenes 2 --out " + shell_quote(path("x"))).exit_code, 2);
  EXPECT_EQ(run_radmatch("synth --collection 4 --scene plane --out " + shell_quote(path("x"))).exit_code, 2);
  EXPECT_EQ(run_radmatch("synth --collection 4 --scenes 5 --out " + shell_quote(path("x"))).exit_code, 2);
}

TEST_F(CliShortlist, BadOptionsExitTwoWithAClearMessage) {
  for (const char* k : {"0", "-3", "ten"}) {
    const auto r = run_radmatch("rank " + views() + " --shortlist " + k);
    EXPECT_EQ(r.exit_code, 2) << k;
    EXPECT_NE(r.err.find("--shortlist"), std::string::npos) << r.err;
  }
  std::ofstream(path("pairs.txt")) << path("views/s00_v000.png") << "\t" << path("views/s00_v001.png") << "\n";
  const struct {
    std::string args, says;
  } cases[] = {
      {"--pairs " + shell_quote(path("pairs.txt")) + " --shortlist 2", "--pairs"},
      {views() + " --shortlist-out " + shell_quote(path("l.txt")), "needs --shortlist"},
      {views() + " --shortlist 2 --no-feature-cache", "--no-feature-cache"},
      {views() + " --shortlist 2 --shard 1/2 --shortlist-out " + shell_quote(path("l.txt")), "--shortlist-out"},
      {"--merge " + shell_quote(path("pairs.txt")) + " --shortlist 2", "--merge"},
  };
  for (const auto& c : cases) {
    const auto r = run_radmatch("rank " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.out, "");
  }
  EXPECT_FALSE(std::filesystem::exists(path("l.txt")));
}

TEST_F(CliShortlist, ShortlistOutIsThePairListRankedAndShardsMergeToTheSingleRun) {
  const std::string common = " --seed 1 -j 2 --shortlist 2 --cache " + shell_quote(path("cache"));
  const auto listed = run_radmatch("rank " + views() + common + " --shortlist-out " + shell_quote(path("short.txt")));
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_EQ(listed.out, "");
  const std::string list = read_text(path("short.txt"));
  std::set<std::string> listed_pairs;
  std::stringstream ss(list);
  for (std::string line; std::getline(ss, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    EXPECT_LT(line.substr(0, tab), line.substr(tab + 1));  // the images in input (sorted) order
    listed_pairs.insert(line.substr(0, tab) + " " + line.substr(tab + 1));
  }
  // Each of 12 images with its 2 nearest: between 12 and 24 pairs, not the 66 of all.
  EXPECT_GE(listed_pairs.size(), 12u);
  EXPECT_LE(listed_pairs.size(), 24u);

  const auto single = run_radmatch("rank " + views() + common + " --header --json " + shell_quote(path("single.json")) +
                                   " --timing");
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_NE(single.err.find("shortlist "), std::string::npos) << single.err;
  EXPECT_EQ(pairs_of(single.out.substr(single.out.find('\n') + 1)), listed_pairs);
  // The pairs file ranks the same pairs in the same order: the same TSV.
  const auto from_file = run_radmatch("rank --pairs " + shell_quote(path("short.txt")) + " --seed 1 -j 2 --header --cache " +
                                      shell_quote(path("cache")));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_EQ(from_file.out, single.out);
  // The reports carry the pair's similarity.
  std::ifstream jf(path("single.json"));
  const auto j = nlohmann::json::parse(jf);
  ASSERT_EQ(j.size(), listed_pairs.size());
  for (const auto& report : j) {
    const double s = report.at("rank").at("similarity");
    EXPECT_GT(s, -1.0);
    EXPECT_LE(s, 1.0);
  }

  // Three shards, each shortlisting the whole collection again: the single run's bytes.
  std::string shards;
  for (int k = 1; k <= 3; ++k) {
    const std::string json = path("s" + std::to_string(k) + ".json");
    const auto s = run_radmatch("rank " + views() + common + " --shard " + std::to_string(k) + "/3 --json " + shell_quote(json));
    ASSERT_TRUE(s.exit_code == 0 || s.exit_code == 1) << s.err;
    shards += " " + shell_quote(json);
  }
  const auto merged = run_radmatch("rank --header --merge" + shards);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(merged.out, single.out);
  // A shard of another shortlist (K = 3) does not merge with these.
  const auto k3 = run_radmatch("rank " + views() + " --seed 1 -j 2 --shortlist 3 --cache " + shell_quote(path("cache")) +
                               " --shard 1/3 --json " + shell_quote(path("k3.json")));
  ASSERT_TRUE(k3.exit_code == 0 || k3.exit_code == 1) << k3.err;
  const auto mixed = run_radmatch("rank --merge " + shell_quote(path("k3.json")) + " " + shell_quote(path("s2.json")) + " " +
                                  shell_quote(path("s3.json")));
  EXPECT_EQ(mixed.exit_code, 2) << mixed.err;

  // --window adds the neighbours in input order: a superset.
  const auto win = run_radmatch("rank " + views() + common + " --window 3 --shortlist-out " + shell_quote(path("win.txt")));
  ASSERT_EQ(win.exit_code, 0) << win.err;
  const std::string wl = read_text(path("win.txt"));
  std::stringstream ws(wl);
  int n = 0;
  for (std::string line; std::getline(ws, line);) n += !line.empty() && line[0] != '#';
  EXPECT_GE(n, static_cast<int>(listed_pairs.size()));
  for (const std::string& p : listed_pairs) {
    const std::string tabbed = p.substr(0, p.find(' ')) + "\t" + p.substr(p.find(' ') + 1) + "\n";
    EXPECT_NE(wl.find(tabbed), std::string::npos) << p;
  }
  EXPECT_NE(wl.find(path("views/s00_v000.png") + "\t" + path("views/s00_v003.png") + "\n"), std::string::npos);
}

}  // namespace
