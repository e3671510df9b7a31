// A fuzz suite over every kind of input file the tool reads: images (JPEG, PNG), the matches
// file, the pairs file, a JSON report. Each seed file is mutated many times (truncated at a
// random offset, bits flipped, a span overwritten with random bytes, garbage appended, header
// sizes made huge, text fields replaced by nan/inf/huge/negative numbers or binary junk) and
// given to the subcommand that reads it. The contract, for every case: exit 0, 1 or 2 (never a
// signal, never "internal error"), no hang (a timeout), bounded memory (ulimit -v), on exit 2
// one line on stderr, the input file unchanged, no temporary or partial file left behind.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <random>
#include <sstream>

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

// The classes of input issue 39 added, mutated at random: correspondences that cannot
// determine a model (on a line within the noise, in a cluster of a few pixels, one row or two
// repeated), which must never give a model (exit 1, or 2 when too few); every kind of input file
// through a named pipe whose writer comes as radmatch opens it (images, matches, reports, their
// mutants); report frames (scale, centre) an image cannot have, exit 2; output folders reached
// through symbolic links, followed unless they lead into the input tree.
TEST_F(FuzzInputs, DegenerateDataPipesAndReportFramesKeepTheContract) {
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Degenerate correspondences.
  for (int k = 0; k < 12; ++k) {
    const int n = 10 + static_cast<int>(rng() % 290);
    const double noise = 0.8 * u(rng), radius = 3.0 * u(rng), angle = 3.14159 * u(rng);
    std::ostringstream rows;
    for (int i = 0; i < n; ++i) {
      const double t = 300 * u(rng), e1 = noise * (u(rng) - 0.5), e2 = noise * (u(rng) - 0.5);
      switch (k % 4) {
        case 0:  // a line in both images
          rows << 10 + t * std::cos(angle) + e1 << " " << 10 + t * std::sin(angle) + e2 << " " << 12 + t * std::cos(angle)
               << " " << 11 + t * std::sin(angle) + e1 << "\n";
          break;
        case 1:  // a cluster in image 2 only
          rows << 10 + t << " " << 10 + 220 * u(rng) << " " << 150 + radius * u(rng) << " " << 100 + radius * u(rng) << "\n";
          break;
        case 2: rows << "100 80 103 82\n"; break;        // one row repeated
        case 3: rows << (i % 2 ? "100 80 103 82\n" : "200 150 205 149\n"); break;  // two rows
      }
    }
    const std::string f = path("d" + std::to_string(k) + ".txt");
    write(f, rows.str());
    const char* model = k % 3 == 0 ? "auto" : k % 3 == 1 ? "H" : "F";
    const auto before = exits_;
    check("estimate " + shell_quote(f) + " --size1 320x240 --size2 320x240 --max-iterations 500 --model " + model, f,
          dir_, "degenerate matches");
    EXPECT_EQ(exits_[0], before.count(0) ? before.at(0) : 0) << "a model from degenerate correspondences: " << f;
  }
  // Named pipes: each kind of input, good and mutated, written as radmatch reads it.
  const std::string fifo_jpg = path("fifo.jpg"), fifo_txt = path("fifo.txt"), fifo_json = path("fifo.json");
  for (const std::string& p : {fifo_jpg, fifo_txt, fifo_json}) ASSERT_EQ(mkfifo(p.c_str(), 0600), 0);
  // A writer that blocks until radmatch opens the pipe; released afterwards if it never did.
  auto through_pipe = [&](const std::string& fifo, const std::string& bytes, const std::string& args,
                          const std::string& what) {
    const std::string src = path("src.bin");
    write(src, bytes);
    ASSERT_EQ(std::system(("(cat " + shell_quote(src) + " > " + shell_quote(fifo) + " 2>/dev/null) &").c_str()), 0);
    check(args, src, path("out"), what);
    const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd >= 0) {
      usleep(20000);
      ::close(fd);
    }
  };
  const std::string jpeg = read_text(path("seed.jpg")), matches = read_text(path("seed.txt"));
  std::vector<std::string> images = {jpeg};
  for (const std::string& m : binary_mutants(jpeg, rng, 3)) images.push_back(m);
  for (const std::string& im : images)
    through_pipe(fifo_jpg, im, "pair " + shell_quote(fifo_jpg) + " " + shell_quote(path("other.jpg")) + " --matcher ncc",
                 "piped image");
  std::vector<std::string> texts = {matches};
  for (const std::string& m : text_mutants(matches, rng, 3)) texts.push_back(m);
  for (const std::string& t : texts)
    through_pipe(fifo_txt, t, "estimate " + shell_quote(fifo_txt) + " --size1 320x240 --size2 320x240 --max-iterations 200",
                 "piped matches");
  // Report frames.
  const char* scales[] = {"160.0", "80", "320", "1e-300", "1e300", "-160"};
  const char* centres[] = {"[159.5,119.5]", "[-0.5,-0.5]", "[319.5,239.5]", "[400,119.5]", "[159.5,-1]", "[1e300,0]"};
  int frames_refused = 0;
  for (int k = 0; k < 12; ++k) {
    const int si = static_cast<int>(rng() % std::size(scales)), ci = static_cast<int>(rng() % std::size(centres));
    const std::string report = std::string(R"({"report_version":1,"images":[{"path":"a","width":320,"height":240,"center":)") +
                               centres[ci] + R"(,"scale":)" + scales[si] + R"(}],"models":{"F":{"lambda":[-0.2,-0.2]}},"selected_model":"F"})";
    const std::string f = path("frame" + std::to_string(k) + ".json");
    write(f, report);
    const auto before = exits_;
    const std::string args = "undistort " + shell_quote(path("seed.jpg")) + " --from " + shell_quote(f) + " --out " +
                             shell_quote(path("out")) + " --overwrite";
    check(args, f, path("out"), "report frame");
    const bool valid = si == 0 && ci <= 2;
    const int refused = exits_[2] - (before.count(2) ? before.at(2) : 0);
    if (!valid) {
      EXPECT_EQ(refused, 1) << report;  // a valid frame may still fail the warp (a corner centre)
    }
    frames_refused += refused;
    if (k == 11) through_pipe(fifo_json, report, "undistort " + shell_quote(path("seed.jpg")) + " --from " +
                                                     shell_quote(fifo_json) + " --out " + shell_quote(path("out")) +
                                                     " --overwrite",
                              "piped report");
  }
  EXPECT_GT(frames_refused, 0);
  // Output folders reached through symbolic links: followed elsewhere, refused into the inputs.
  namespace fs = std::filesystem;
  for (const char* folder : {"in/sub", "scratch"}) fs::create_directories(path(folder));
  for (const auto& [from, to] : {std::pair{"seed.jpg", "in/a.jpg"}, std::pair{"seed.png", "in/sub/b.png"}})
    fs::copy_file(path(from), path(to));
  // link → target; to_link is a link to a link.
  for (const auto& [link, target] : {std::pair{"to_scratch", "scratch"}, std::pair{"to_link", "to_scratch"},
                                     std::pair{"to_in", "in"}, std::pair{"to_sub", "in/sub"},
                                     std::pair{"scratch/back_to_in", "in"}})
    fs::create_directory_symlink(path(target), path(link));
  const std::pair<std::string, bool> outs[] = {{path("to_scratch"), true},       {path("to_link"), true},
                                               {path("to_scratch/new"), true},   {path("to_in"), false},
                                               {path("to_sub"), false},          {path("to_in/sub/deeper"), false},
                                               {path("to_scratch/back_to_in"), false}};
  for (const auto& [out, followed] : outs) {
    const auto before = exits_;
    check("undistort " + shell_quote(path("in")) + " -r --lambda -0.1 --overwrite --out " + shell_quote(out),
          path("in/a.jpg"), path("scratch"), "linked output folder");
    const int code = followed ? 0 : 2;
    EXPECT_EQ(exits_[code] - (before.count(code) ? before.at(code) : 0), 1) << out;
  }
  EXPECT_EQ(radmatch::testing::files_under(path("in")), (std::vector<std::string>{"a.jpg", "sub/b.png"}));
  for (const auto& [code, n] : exits_) std::printf("exit %d: %d cases\n", code, n);
}

// Nasty values for every numeric option of every command, and outputs that are inputs in
// other spellings: exit 2 with one line, nothing written, the inputs unchanged.
TEST_F(FuzzInputs, NastyOptionValuesAndOutputsOverInputsKeepTheContract) {
  static const char* kValues[] = {"nan", "-nan", "inf", "-inf", "1e309", "-1", "9999999999", "1e9", "0x", "",
                                  "99999999999999999999", "0x10"};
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
      // Integer options: past a 64-bit type, hex (issue 39).
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--score-column"},
      {"pair " + a + " " + b, "--seed"},
      {"pair " + a + " " + b, "--min-verified"},
      {"rank " + a + " " + b, "--seed"},
      {"rank " + a + " " + b, "--top"},
      {"undistort " + a + " --lambda -0.1 --out " + shell_quote(out), "--jobs"},
      {"synth --out " + shell_quote(path("s")), "--seed"},
      {"synth --out " + shell_quote(path("s")), "--n"},
      {"estimate " + m + " --size1 320x240 --size2 320x240", "--center2"},
      {"undistort " + a + " --lambda -0.1 --out " + shell_quote(out), "--center"},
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
