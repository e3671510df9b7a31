// `radmatch rank` end to end on small rendered pairs: the TSV, the ranking, --top/--header,
// --pairs, a failing pair, determinism.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "support/images.h"
#include "support/rendered_scenes.h"
#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;
namespace synth = radmatch::synth;

namespace {

struct Row {
  double score = 0;
  int f = 0, h = 0;
  double l1 = 0, l2 = 0;
  std::string a, b;
};

std::vector<Row> parse_tsv(const std::string& text, bool header = false) {
  std::vector<Row> rows;
  std::stringstream ss(text);
  std::string line;
  bool first = true;
  while (std::getline(ss, line)) {
    if (first && header) {
      EXPECT_EQ(line, "score\tf_inliers\th_inliers\tlambda1\tlambda2\timage1\timage2");
      first = false;
      continue;
    }
    first = false;
    std::vector<std::string> c;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, '\t')) c.push_back(f);
    EXPECT_EQ(c.size(), 7u) << line;
    if (c.size() != 7) continue;
    Row r;
    r.score = c[0] == "nan" ? NAN : std::stod(c[0]);
    r.f = std::stoi(c[1]);
    r.h = std::stoi(c[2]);
    r.l1 = c[3] == "nan" ? NAN : std::stod(c[3]);
    r.l2 = c[4] == "nan" ? NAN : std::stod(c[4]);
    r.a = c[5];
    r.b = c[6];
    rows.push_back(r);
  }
  return rows;
}

// Rendered pairs shared by all tests (rendering is the slow part): a general 3D scene
// (g1, g2) and a plane (p1, p2), 400x300, λ1 −0.2, λ2 −0.4.
using CliRank = radmatch::testing::RenderedScenes;

TEST_F(CliRank, PairsFileRanksGeneralSceneFirstAndPlaneScoresHigh) {
  {
    std::ofstream f(path("pairs.txt"));
    f << "# seed candidates\n" << path("p1.png") << " " << path("p2.png") << "\n\n" << path("g1.png") << "\t" << path("g2.png") << "\n";
  }
  const auto r = run_radmatch("rank --pairs " + shell_quote(path("pairs.txt")) + " --seed 1 --header --json " + shell_quote(path("r.json")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // quiet when stderr is not a terminal
  const auto rows = parse_tsv(r.out, true);
  ASSERT_EQ(rows.size(), 2u);
  // The general scene is the better seed; paths printed exactly as given.
  EXPECT_EQ(rows[0].a, path("g1.png"));
  EXPECT_EQ(rows[0].b, path("g2.png"));
  EXPECT_EQ(rows[1].a, path("p1.png"));
  EXPECT_LT(rows[0].score, rows[1].score);
  EXPECT_LE(rows[0].score, 0.5);
  EXPECT_GE(rows[1].score, 0.85);
  for (const auto& row : rows) {
    EXPECT_GE(row.f, 50);
    EXPECT_NEAR(row.score, static_cast<double>(row.h) / row.f, 1e-4);
  }
  // With distortion in the model the plane's λs are found (F's, separate distortion) when
  // determined; the columns are empty (nan) when not, as since issue 37 (each image's centre
  // its own nuisance for separate λ's) this plane's F's are not.
  if (!std::isnan(rows[1].l1)) {
    EXPECT_NEAR(rows[1].l1, -0.2, 0.05);
    EXPECT_NEAR(rows[1].l2, -0.4, 0.05);
  }
  // The full reports, in ranking order.
  std::ifstream jf(path("r.json"));
  const auto j = nlohmann::json::parse(jf);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].at("command"), "rank");
  EXPECT_EQ(j[0].at("models").at("F").at("inliers").get<int>(), rows[0].f);
  EXPECT_NEAR(j[1].at("seed_score").get<double>(), rows[1].score, 1e-4);
}

TEST_F(CliRank, PinholeModelsMistakeThePlaneForLessPlanar) {
  const std::string imgs = shell_quote(path("p1.png")) + " " + shell_quote(path("p2.png"));
  const auto aware = run_radmatch("rank " + imgs + " --seed 1");
  const auto pin = run_radmatch("rank " + imgs + " --seed 1 --pinhole");
  ASSERT_EQ(aware.exit_code, 0) << aware.err;
  ASSERT_EQ(pin.exit_code, 0) << pin.err;
  const auto a = parse_tsv(aware.out), p = parse_tsv(pin.out);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_LT(p[0].score, a[0].score - 0.2);
  EXPECT_EQ(p[0].l1, 0.0);
  EXPECT_EQ(p[0].l2, 0.0);
}

TEST_F(CliRank, FailingPairGetsNanAndTheRankingGoesOn) {
  {
    std::ofstream f(path("broken.png"));
    f << "not an image";
  }
  const auto r = run_radmatch("rank " + shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " + shell_quote(path("broken.png")) +
                              " --seed 1 --matcher ncc");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = parse_tsv(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].a, path("g1.png"));
  EXPECT_EQ(rows[0].b, path("g2.png"));
  EXPECT_TRUE(std::isfinite(rows[0].score));
  for (int k : {1, 2}) {
    EXPECT_TRUE(std::isnan(rows[k].score));
    EXPECT_EQ(rows[k].b, path("broken.png"));
  }
  EXPECT_NE(r.err.find("broken.png"), std::string::npos) << r.err;

  // Nothing scored: exit 1; bad usage: exit 2.
  const auto none = run_radmatch("rank " + shell_quote(path("g1.png")) + " " + shell_quote(path("broken.png")));
  EXPECT_EQ(none.exit_code, 1) << none.err;
  EXPECT_EQ(parse_tsv(none.out).size(), 1u);
  EXPECT_EQ(run_radmatch("rank " + shell_quote(path("g1.png"))).exit_code, 2);
  EXPECT_EQ(run_radmatch("rank --pairs " + shell_quote(path("missing.txt"))).exit_code, 2);
}

TEST_F(CliRank, FolderTopWindowAndDeterminism) {
  const std::string folder = path("set");
  std::filesystem::create_directories(folder);
  for (const char* n : {"g1.png", "g2.png", "p1.png", "p2.png"})
    std::filesystem::copy_file(path(n), folder + "/" + n, std::filesystem::copy_options::overwrite_existing);
  const auto all = run_radmatch("rank " + shell_quote(folder) + " --seed 7 --jobs 2");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const auto rows = parse_tsv(all.out);
  ASSERT_EQ(rows.size(), 6u);  // every pair of 4
  // Sorted: pairs with >= 50 F inliers by increasing score first, then the rest.
  size_t k = 0;
  for (; k < rows.size() && rows[k].f >= 50 && std::isfinite(rows[k].score); ++k) {
    if (k) {
      EXPECT_LE(rows[k - 1].score, rows[k].score);
    }
  }
  for (size_t m = k; m < rows.size(); ++m) EXPECT_FALSE(rows[m].f >= 50 && std::isfinite(rows[m].score));
  EXPECT_EQ(rows[0].a, folder + "/g1.png");
  EXPECT_EQ(rows[0].b, folder + "/g2.png");

  // The same seed, other job counts: identical output.
  EXPECT_EQ(run_radmatch("rank " + shell_quote(folder) + " --seed 7 --jobs 1").out, all.out);
  EXPECT_EQ(run_radmatch("rank " + shell_quote(folder) + " --seed 7 --jobs 2 --no-feature-cache").out, all.out);

  const auto top = run_radmatch("rank " + shell_quote(folder) + " --seed 7 --top 2 --header");
  ASSERT_EQ(top.exit_code, 0);
  const auto trows = parse_tsv(top.out, true);
  ASSERT_EQ(trows.size(), 2u);
  EXPECT_EQ(trows[0].a, rows[0].a);
  EXPECT_EQ(trows[1].b, rows[1].b);

  // --window 1: neighbours in sorted order only (g1-g2, g2-p1, p1-p2).
  const auto win = run_radmatch("rank " + shell_quote(folder) + " --seed 7 --window 1");
  EXPECT_EQ(parse_tsv(win.out).size(), 3u);
}

TEST_F(CliRank, DiskCacheGivesTheSameRankingAndIsReadBack) {
  const std::string cache = path("cache");
  const std::string args = "rank " + shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " + shell_quote(path("p1.png")) +
                           " --seed 3 --timing --cache " + shell_quote(cache);
  const auto plain = run_radmatch("rank " + shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " + shell_quote(path("p1.png")) +
                                  " --seed 3");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto first = run_radmatch(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(first.out, plain.out);
  EXPECT_NE(first.err.find("(0 sets read from the disk cache)"), std::string::npos) << first.err;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(cache)) files += e.is_regular_file();
  EXPECT_GE(files, 3);  // at least the Harris corners of each image
  const auto second = run_radmatch(args);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.out, plain.out);
  EXPECT_EQ(second.err.find("(0 sets read from the disk cache)"), std::string::npos) << second.err;

  EXPECT_EQ(run_radmatch(args + " --no-feature-cache").exit_code, 2);
  std::ofstream(path("plainfile")) << "x";
  const auto bad = run_radmatch("rank " + shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " --cache " +
                                shell_quote(path("plainfile") + "/sub"));
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_NE(bad.err.find("plainfile/sub"), std::string::npos) << bad.err;
}

}  // namespace

// Sharding and merging: the shards of one pair list (--shard K/N), merged from their --json
// reports (--merge), print exactly the ranking of one run; a missing or repeated shard is bad
// input; a shard without pairs is empty and not a failure.
TEST_F(CliRank, ShardsMergeIntoTheRankingOfOneRun) {
  const std::string imgs = shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " +
                           shell_quote(path("p1.png")) + " " + shell_quote(path("p2.png"));
  const auto whole = run_radmatch("rank " + imgs + " --seed 1 --header -j 1");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  ASSERT_EQ(parse_tsv(whole.out, true).size(), 6u);
  std::string shards;
  for (int k = 1; k <= 4; ++k) {
    const std::string json = path("shard" + std::to_string(k) + ".json");
    const auto s = run_radmatch("rank " + imgs + " --seed 1 -j 1 --shard " + std::to_string(k) + "/4 --json " +
                                shell_quote(json));
    // 1: none of this shard's pairs scored (the two images of different scenes share too little).
    ASSERT_TRUE(s.exit_code == 0 || s.exit_code == 1) << s.err;
    EXPECT_EQ(parse_tsv(s.out).size(), k <= 2 ? 2u : 1u);  // 6 pairs round robin over 4 shards
    shards += " " + shell_quote(json);
  }
  const auto merged = run_radmatch("rank --header --merge" + shards + " --json " + shell_quote(path("merged.json")));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(merged.out, whole.out);
  std::ifstream jf(path("merged.json"));
  const auto j = nlohmann::json::parse(jf);
  ASSERT_EQ(j.size(), 6u);
  const auto rows = parse_tsv(merged.out, true);
  for (size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(j[k].at("rank").at("images")[0], rows[k].a);

  // A shard missing, or merged twice: exit 2, naming the problem.
  const auto missing = run_radmatch("rank --merge " + shell_quote(path("shard1.json")) + " " +
                                    shell_quote(path("shard2.json")) + " " + shell_quote(path("shard3.json")));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("a shard is missing"), std::string::npos) << missing.err;
  const auto twice = run_radmatch("rank --merge" + shards + " " + shell_quote(path("shard4.json")));
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.err.find("is also in"), std::string::npos) << twice.err;
  // More shards than pairs: an empty shard, exit 0; a bad shard spec: exit 2.
  const auto empty = run_radmatch("rank " + imgs + " --shard 7/7");
  EXPECT_EQ(empty.exit_code, 0) << empty.err;
  EXPECT_EQ(empty.out, "");
  EXPECT_EQ(run_radmatch("rank " + imgs + " --shard 0/3").exit_code, 2);
  EXPECT_EQ(run_radmatch("rank " + imgs + " --shard 4/3").exit_code, 2);
  EXPECT_EQ(run_radmatch("rank " + imgs + " --merge " + shell_quote(path("shard1.json"))).exit_code, 2);
}

// Issue 17's recipe: three shards run by GNU parallel (Debian's `parallel`, installed by
// scripts/setup.sh), merged: byte for byte the TSV of one run.
TEST_F(CliRank, ThreeShardsThroughGnuParallelMergeToTheSingleRunsBytes) {
  if (std::system("parallel --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "GNU parallel is not installed";
  const std::string imgs = shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " +
                           shell_quote(path("p1.png")) + " " + shell_quote(path("p2.png"));
  const auto whole = run_radmatch("rank " + imgs + " --seed 2 --header -j 1");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const std::string dir = path("gnu");
  std::filesystem::create_directories(dir);
  const std::string cmd = "cd " + shell_quote(dir) + " && parallel --will-cite --halt now,fail=1 '" +
                          std::string(RADMATCH_BINARY) + " rank " + imgs +
                          " --seed 2 -j 1 --shard {}/3 --json shard{}.json > /dev/null || [ $? -eq 1 ]' ::: 1 2 3 && " +
                          std::string(RADMATCH_BINARY) + " rank --header --merge shard1.json shard2.json shard3.json > merged.tsv";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(radmatch::testing::read_text(dir + "/merged.tsv"), whole.out);
}

// A damaged shard file (cut short), a foreign JSON file, and a shard of another pair list are
// each refused with exit 2, naming the file.
TEST_F(CliRank, DamagedOrForeignShardIsRefusedNamingIt) {
  const std::string imgs = shell_quote(path("g1.png")) + " " + shell_quote(path("g2.png")) + " " + shell_quote(path("p1.png"));
  for (int k = 1; k <= 2; ++k) {
    const auto s = run_radmatch("rank " + imgs + " --seed 1 -j 1 --matcher ncc --shard " + std::to_string(k) + "/2 --json " +
                                shell_quote(path("part" + std::to_string(k) + ".json")));
    ASSERT_TRUE(s.exit_code == 0 || s.exit_code == 1) << s.err;
  }
  ASSERT_EQ(run_radmatch("rank --merge " + shell_quote(path("part1.json")) + " " + shell_quote(path("part2.json"))).exit_code, 0);
  const std::string text = radmatch::testing::read_text(path("part2.json"));
  std::ofstream(path("cut.json")) << text.substr(0, text.size() / 2);
  std::ofstream(path("foreign.json")) << R"([{"command": "pair", "images": ["a.png", "b.png"]}])";
  std::ofstream(path("object.json")) << R"({"rank": {}})";
  // The same images in another order: another list of the same length.
  const auto other = run_radmatch("rank " + shell_quote(path("p1.png")) + " " + shell_quote(path("g1.png")) + " " +
                                  shell_quote(path("g2.png")) + " --seed 1 -j 1 --matcher ncc --shard 2/2 --json " +
                                  shell_quote(path("other2.json")));
  ASSERT_TRUE(other.exit_code == 0 || other.exit_code == 1) << other.err;
  for (const char* bad : {"cut.json", "foreign.json", "object.json", "other2.json"}) {
    const auto r = run_radmatch("rank --merge " + shell_quote(path("part1.json")) + " " + shell_quote(path(bad)));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << bad;
  }
  const auto r = run_radmatch("rank --merge " + shell_quote(path("part1.json")) + " " + shell_quote(path("other2.json")));
  EXPECT_NE(r.err.find("another pair list"), std::string::npos) << r.err;
}
