// A fuzz suite over every kind of input file the tool reads: images (JPEG, PNG), the matches
// file, the pairs file, a JSON report. Each seed file is mutated many times (truncated at a
// random offset, bits flipped, a span overwritten with random bytes, garbage appended, header
// sizes made huge, text fields replaced by nan/inf/huge/negative numbers or binary junk) and
// given to the subcommand that reads it. The contract, for every case: exit 0, 1 or 2 (never a
// signal, never "internal error"), no hang (a timeout), bounded memory (ulimit -v), on exit 2
// one line on stderr, the input file unchanged, no temporary or partial file left behind.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <cstdio>
#include <functional>
#include <map>
#include <random>

#include "support/images.h"
#include "support/run.h"

using radmatch::testing::has_temp_files;
using radmatch::testing::make_temp_dir;
using radmatch::testing::read_text;
using radmatch::testing::run_radmatch_bounded;
using radmatch::testing::shell_quote;

namespace {

constexpr int kTimeoutS = 30;
constexpr long kMemoryMb = 2048;

class FuzzInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    const cv::Mat im = radmatch::testing::write_noise_image(path("seed.jpg"), path("seed.png"), 2.0);
    cv::imwrite(path("other.jpg"), im(cv::Rect(8, 6, 300, 220)).clone(), {cv::IMWRITE_JPEG_QUALITY, 90});
    std::ofstream m(path("seed.txt"));
    m << "# x1 y1 x2 y2\n";
    std::mt19937 rng(5);
    for (int i = 0; i < 60; ++i) {
      const double x = 10 + rng() % 300, y = 10 + rng() % 220;
      m << x << " " << y << " " << x + 3.5 << " " << y - 2.25 << "\n";
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // Runs `args` (which reads `input`) and checks the contract; `out_dir` must hold no
  // temporary files afterwards.
  void check(const std::string& args, const std::string& input, const std::string& out_dir, const std::string& what) {
    const std::string before = read_text(input);
    const auto r = run_radmatch_bounded(args, kTimeoutS, kMemoryMb);
    ++cases_;
    ++exits_[r.exit_code];
    SCOPED_TRACE(what + ": radmatch " + args + "\nstderr: " + r.err);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos);
    if (r.exit_code == 2) {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
      EXPECT_EQ(r.err.rfind("radmatch: ", 0), 0u);
    }
    EXPECT_EQ(read_text(input), before) << "the input changed";
    if (std::filesystem::exists(out_dir)) {
      EXPECT_FALSE(has_temp_files(out_dir));
    }
  }

  // Binary mutations of `seed`, written to `name`.
  std::vector<std::string> binary_mutants(const std::string& seed, std::mt19937& rng, int count) {
    std::vector<std::string> out;
    for (int k = 0; k < count; ++k) {
      std::string s = seed;
      switch (k % 5) {
        case 0: s.resize(rng() % s.size()); break;                                     // truncated
        case 1:  // bits flipped
          for (int b = 0; b < 1 + static_cast<int>(rng() % 8); ++b) s[rng() % s.size()] ^= static_cast<char>(1 << (rng() % 8));
          break;
        case 2: {                                                                        // a span overwritten
          const size_t at = rng() % s.size();
          for (size_t i = at; i < std::min(s.size(), at + 16); ++i) s[i] = static_cast<char>(rng());
          break;
        }
        case 3: for (int i = 0; i < 64; ++i) s.push_back(static_cast<char>(rng())); break;  // garbage appended
        case 4:                                                                          // header bytes maxed
          for (size_t i = 12; i < std::min<size_t>(s.size(), 40); ++i)
            if (rng() % 3 == 0) s[i] = static_cast<char>(0xFF);
          break;
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  // Text mutations: a field replaced by a nasty token, binary junk, a huge line, truncation.
  std::vector<std::string> text_mutants(const std::string& seed, std::mt19937& rng, int count) {
    static const char* kTokens[] = {"nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "-5",
                                    "99999999999999999999", "0x1p9999", "", "\x01\x02", "1,2", "--json"};
    std::vector<std::string> out;
    for (int k = 0; k < count; ++k) {
      std::string s = seed;
      if (k % 4 == 3) {
        s.resize(rng() % s.size());
      } else if (k % 4 == 2) {
        s.insert(rng() % s.size(), std::string(100000, '7'));
      } else {
        for (int t = 0; t < 1 + k % 3; ++t) {
          size_t at = rng() % s.size();
          while (at > 0 && s[at - 1] != ' ' && s[at - 1] != '\n' && s[at - 1] != '"') --at;
          size_t end = at;
          while (end < s.size() && s[end] != ' ' && s[end] != '\n' && s[end] != ',' && s[end] != ']') ++end;
          s.replace(at, end - at, kTokens[rng() % std::size(kTokens)]);
        }
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  void write(const std::string& file, const std::string& bytes) const {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }

  std::string dir_;
  int cases_ = 0;
  std::map<int, int> exits_;  // exit code → cases
};

TEST_F(FuzzInputs, ImagesMatchesPairsAndReportsKeepTheContract) {
  std::mt19937 rng(20261215);
  const std::string out = path("out");
  // Images, through pair and undistort.
  for (const char* ext : {"jpg", "png"}) {
    const std::string seed = read_text(path(std::string("seed.") + ext));
    int k = 0;
    for (const std::string& m : binary_mutants(seed, rng, 10)) {
      const std::string f = path("m" + std::to_string(k++) + "." + ext);
      write(f, m);
      check("pair " + shell_quote(f) + " " + shell_quote(path("other.jpg")) + " --matcher ncc", f, dir_, "image");
      check("undistort " + shell_quote(f) + " --lambda -0.2 --out " + shell_quote(out) + " --overwrite", f, out, "image");
    }
  }
  // Matches files, through estimate.
  const std::string matches = read_text(path("seed.txt"));
  int k = 0;
  for (const std::string& m : text_mutants(matches, rng, 16)) {
    const std::string f = path("m" + std::to_string(k++) + ".txt");
    write(f, m);
    check("estimate " + shell_quote(f) + " --size1 320x240 --size2 320x240 --max-iterations 200", f, dir_, "matches");
  }
  // Pairs files, through rank.
  const std::string pairs = path("seed.jpg") + " " + path("other.jpg") + "\n" + path("other.jpg") + "\t" +
                            path("seed.png") + "\n# comment\n";
  for (const std::string& m : text_mutants(pairs, rng, 8)) {
    const std::string f = path("p" + std::to_string(k++) + ".txt");
    write(f, m);
    check("rank --pairs " + shell_quote(f) + " --max-iterations 200", f, dir_, "pairs");
  }
  // Reports, through undistort --from.
  const std::string report =
      R"({"report_version":1,"images":[{"path":"a","width":320,"height":240,"center":[159.5,119.5],"scale":160.0},)"
      R"({"path":"b","width":320,"height":240,"center":[159.5,119.5],"scale":160.0}],)"
      R"("models":{"F":{"lambda":[-0.2,-0.2]}},"selected_model":"F"})";
  for (const std::string& m : text_mutants(report, rng, 12)) {
    const std::string f = path("r" + std::to_string(k++) + ".json");
    write(f, m);
    check("undistort " + shell_quote(path("seed.jpg")) + " --from " + shell_quote(f) + " --out " + shell_quote(out) +
              " --overwrite",
          f, out, "report");
  }
  EXPECT_EQ(cases_, 2 * 2 * 10 + 16 + 8 + 12);
  // The mutations reach past the first checks: some cases still succeed or find no model.
  EXPECT_GT(exits_[2], 0);
  EXPECT_GT(exits_[0] + exits_[1], 0);
  for (const auto& [code, n] : exits_) std::printf("exit %d: %d cases\n", code, n);
}

// Nasty values for every numeric option of every command, and outputs that are inputs in
// other spellings: exit 2 with one line, nothing written, the inputs unchanged.
TEST_F(FuzzInputs, NastyOptionValuesAndOutputsOverInputsKeepTheContract) {
  static const char* kValues[] = {"nan", "-nan", "inf", "-inf", "1e309", "-1", "9999999999", "1e9", "0x", ""};
  const std::string a = shell_quote(path("seed.jpg")), b = shell_quote(path("other.jpg"));
  const std::string m = shell_quote(path("seed.txt"));
  const std::string out = path("out");
  struct Option {
    std::string command, flag;
  };
  const Option options[] = {
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--threshold"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--confidence"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--max-iterations"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--seed"},
      {"estimate " + m + " --size2 320x240", "--size1"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--center1"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--lambda-range"},
      {"pair " + a + " " + b, "--ncc-threshold"},
      {"pair " + a + " " + b, "--ratio"},
      {"pair " + a + " " + b, "--window"},
      {"pair " + a + " " + b, "--patch-radius"},
      {"pair " + a + " " + b, "--max-points"},
      {"pair " + a + " " + b, "--candidates"},
      {"rank " + a + " " + b, "--f-threshold"},
      {"rank " + a + " " + b, "--h-threshold"},
      {"rank " + a + " " + b, "--jobs"},
      {"undistort " + a + " --out " + shell_quote(out), "--lambda"},
      {"undistort " + a + " --out " + shell_quote(out), "--lambda-px"},
      {"undistort " + a + " --lambda -0.1 --out " + shell_quote(out), "--quality"},
      {"undistort " + a + " --lambda -0.1 --export-opencv " + shell_quote(path("cam.yml")), "--focal"},
      {"synth --out " + shell_quote(path("s")), "--noise"},
      {"synth --out " + shell_quote(path("s")), "--lambda1"},
      {"synth --render --out " + shell_quote(path("s")), "--size1"},
  };
  int refused = 0, total = 0;
  for (const Option& o : options)
    for (const char* v : kValues) {
      // "1e9" is a fine value for some options (an iteration cap, a seed, a size is not): only
      // the contract is checked, and that most values are refused.
      const std::string args = o.command + " " + o.flag + " " + shell_quote(v);
      const auto r = run_radmatch_bounded(args, kTimeoutS, kMemoryMb);
      SCOPED_TRACE("radmatch " + args + "\nstderr: " + r.err);
      ++total;
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code;
      EXPECT_EQ(r.err.find("internal error"), std::string::npos);
      if (r.exit_code == 2) {
        ++refused;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
      }
    }
  EXPECT_GT(refused, total * 8 / 10) << refused << " of " << total;
  EXPECT_FALSE(std::filesystem::exists(out) && has_temp_files(out));

  // Outputs spelled as an input: ./, .., a symbolic link, a hard link.
  std::filesystem::create_directories(path("d"));
  std::filesystem::create_symlink(path("seed.txt"), path("link.txt"));
  std::filesystem::create_hard_link(path("seed.txt"), path("hard.txt"));
  for (const std::string& spelling : {dir_ + "/./seed.txt", dir_ + "/d/../seed.txt", path("link.txt"), path("hard.txt")}) {
    const std::string args =
        "estimate " + m + " --size1 320x240 --size2 320x240 --json " + shell_quote(spelling);
    check(args, path("seed.txt"), dir_, "output over input");
  }
}

}  // namespace
