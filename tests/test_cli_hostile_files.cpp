// Hostile image and input files: not regular files (a folder, a named pipe, /dev/zero), images
// whose headers claim huge sizes (a JPEG, a PNG decompression bomb), corrupt JPEG entropy
// data, a JPEG cut short behind a fake end marker, a corrupt PNG. Each exits 2 with one line
// naming the file, fast, within bounded memory, and writes nothing.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "support/images.h"
#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::read_text;
using radmatch::testing::run_radmatch;
using radmatch::testing::shell_quote;

namespace {

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

class CliHostileFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    radmatch::testing::write_noise_image(path("good.jpg"), path("good.png"), 1.5);
    jpeg_ = read_text(path("good.jpg"));
    png_ = read_text(path("good.png"));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  void write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
  }
  // The offset just after the JPEG marker FF `code` (the first one).
  size_t after_marker(unsigned char code) const {
    for (size_t i = 2; i + 1 < jpeg_.size(); ++i)
      if (static_cast<unsigned char>(jpeg_[i]) == 0xFF && static_cast<unsigned char>(jpeg_[i + 1]) == code) return i + 2;
    return std::string::npos;
  }

  // `radmatch undistort FILE` and `radmatch pair FILE good.jpg` both refuse `file` with exit
  // 2, one stderr line naming it and containing `needle`, in a few seconds and under 1.5 GB of
  // address space; nothing is written.
  // (`pair` only with pair_only: undistort takes a folder as a folder of images, and /dev/zero
  // is not an image by its name.)
  void expect_refused(const std::string& file, const std::string& needle, bool pair_only = false) const {
    const std::string out = path("out");
    std::vector<std::string> commands = {"pair " + shell_quote(file) + " " + shell_quote(path("good.jpg"))};
    if (!pair_only) commands.push_back("undistort " + shell_quote(file) + " --lambda -0.1 --out " + shell_quote(out));
    for (const std::string& args : commands) {
      rlimit saved{};
      getrlimit(RLIMIT_AS, &saved);
      rlimit capped = saved;
      capped.rlim_cur = rlim_t{1500} << 20;
      setrlimit(RLIMIT_AS, &capped);  // inherited by the radmatch process
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = run_radmatch(args);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      setrlimit(RLIMIT_AS, &saved);
      EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
      EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
      EXPECT_LT(s, 20.0) << args;
      if (args.rfind("pair", 0) == 0) {
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      }
    }
    // undistort reports the failed input and writes no output for it.
    EXPECT_TRUE(!std::filesystem::exists(out) || std::filesystem::is_empty(out) ||
                !std::filesystem::exists(out + "/" + std::filesystem::path(file).filename().string()));
  }

  std::string dir_, jpeg_, png_;
};

TEST_F(CliHostileFiles, NotRegularFilesAreRefusedWithoutReadingThem) {
  std::filesystem::create_directories(path("folder.jpg"));
  expect_refused(path("folder.jpg"), "is a folder", true);
  ASSERT_EQ(mkfifo(path("pipe.jpg").c_str(), 0600), 0);
  expect_refused(path("pipe.jpg"), "no writer");  // a pipe with no writer: no hang (10 s at most)
  expect_refused("/dev/zero", "not a regular file", true);
}

TEST_F(CliHostileFiles, HugeDeclaredSizesAreRefusedBeforeAllocating) {
  // SOF0: length (2), precision (1), height (2), width (2).
  const size_t sof = after_marker(0xC0);
  ASSERT_NE(sof, std::string::npos);
  std::string huge = jpeg_;
  huge[sof + 3] = static_cast<char>(30000 >> 8), huge[sof + 4] = static_cast<char>(30000 & 0xFF);
  huge[sof + 5] = static_cast<char>(30000 >> 8), huge[sof + 6] = static_cast<char>(30000 & 0xFF);
  write("huge.jpg", huge);
  expect_refused(path("huge.jpg"), "more than the limit");

  // A PNG whose IHDR claims 40000 x 40000 (its CRC made right): a decompression bomb's header.
  std::string bomb = png_;
  auto put32 = [&](size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) bomb[at + k] = static_cast<char>((v >> (24 - 8 * k)) & 0xFF);
  };
  put32(16, 40000);
  put32(20, 40000);
  put32(29, crc32(reinterpret_cast<const unsigned char*>(bomb.data()) + 12, 17));
  write("bomb.png", bomb);
  expect_refused(path("bomb.png"), "more than the limit");
}

TEST_F(CliHostileFiles, CorruptDataIsReportedNotPaperedOver) {
  // A restart marker in the middle of the entropy-coded data: libjpeg warns and fills in.
  const size_t sos = after_marker(0xDA);
  ASSERT_NE(sos, std::string::npos);
  std::string bad = jpeg_;
  const size_t mid = sos + (bad.size() - sos) / 2;
  bad[mid] = static_cast<char>(0xFF);
  bad[mid + 1] = static_cast<char>(0xD3);
  write("entropy.jpg", bad);
  expect_refused(path("entropy.jpg"), "corrupt JPEG data");

  // Cut in the middle of the scan, with an end-of-image marker appended.
  write("cut.jpg", jpeg_.substr(0, mid) + "\xFF\xD9");
  expect_refused(path("cut.jpg"), "corrupt JPEG data");

  // A flipped byte inside the image data of a PNG (its CRC no longer matches): one line only.
  std::string png = png_;
  const size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  png[idat + 40] ^= 0x55;
  write("crc.png", png);
  expect_refused(path("crc.png"), "corrupt PNG data");

  // The same in a PNG with an alpha channel (decoded by OpenCV's module, not ours).
  cv::Mat rgba(60, 80, CV_8UC4);
  cv::randu(rgba, 0, 256);
  cv::imwrite(path("alpha.png"), rgba);
  std::string alpha = read_text(path("alpha.png"));
  alpha[alpha.find("IDAT") + 20] ^= 0x55;
  write("alpha-crc.png", alpha);
  expect_refused(path("alpha-crc.png"), "corrupt PNG data");
}

TEST_F(CliHostileFiles, ALinkInsideTheOutputFolderIsRefused) {
  // The input tree has a subfolder; the output folder's copy of it is a link elsewhere.
  std::filesystem::create_directories(path("in/sub"));
  std::filesystem::copy_file(path("good.jpg"), path("in/sub/x.jpg"));
  std::filesystem::create_directories(path("out"));
  std::filesystem::create_directories(path("elsewhere"));
  std::filesystem::create_directory_symlink(path("elsewhere"), path("out/sub"));
  const auto r = run_radmatch("undistort " + shell_quote(path("in")) + " -r --lambda -0.1 --out " + shell_quote(path("out")));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("a symbolic link inside the output folder"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(path("elsewhere")));
}

// Inputs named on the command line may be pipes, as in shell scripts: bash's process
// substitution (`pair <(cat a.jpg) <(cat b.jpg)` was exit 2, "not a regular file") and named
// pipes that a writer opens later are read to their end, with the result the files give, and
// within the same bound; a folder walk still skips a named pipe.
TEST_F(CliHostileFiles, PipesOnTheCommandLineAreReadFully) {
  const std::string e = std::string(RADMATCH_SOURCE_DIR) + "/examples/rendered-general/";
  // `script` by bash (process substitution), stdout and stderr kept; the exit code.
  auto bash = [&](const std::string& script, std::string* out = nullptr, std::string* err = nullptr) {
    const std::string cmd = "bash -c " + shell_quote(script + " >" + path("bash.out") + " 2>" + path("bash.err"));
    const int status = std::system(cmd.c_str());
    if (out) *out = read_text(path("bash.out"));
    if (err) *err = read_text(path("bash.err"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  auto models_of = [](const std::string& json) { return nlohmann::json::parse(json).at("models"); };
  const std::string radmatch = RADMATCH_BINARY;
  std::string out, err;
  ASSERT_EQ(bash(radmatch + " pair <(cat " + e + "image1.jpg) <(cat " + e + "image2.jpg) --seed 1 --json -", &out, &err), 0)
      << err;
  const auto files = run_radmatch("pair " + e + "image1.jpg " + e + "image2.jpg --seed 1 --json -");
  ASSERT_EQ(files.exit_code, 0) << files.err;
  EXPECT_EQ(models_of(out), models_of(files.out));
  std::filesystem::copy_file(path("bash.out"), path("report.json"));
  // The matches file and a report, through pipes.
  const std::string sizes = " --size1 640x480 --size2 640x480 --seed 1 --json -";
  ASSERT_EQ(bash(radmatch + " estimate <(cat " + e + "matches.txt)" + sizes, &out, &err), 0) << err;
  const auto m = run_radmatch("estimate " + e + "matches.txt" + sizes);
  EXPECT_EQ(models_of(out), models_of(m.out));
  EXPECT_EQ(bash(radmatch + " undistort " + e + "image1.jpg --from <(cat " + path("report.json") + ") --out " +
                     path("o1"),
                 &out, &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::exists(path("o1/image1.jpg")));
  // A named pipe whose writer comes a moment later.
  ASSERT_EQ(mkfifo(path("m.fifo").c_str(), 0600), 0);
  ASSERT_EQ(std::system(("(sleep 1; cat " + e + "matches.txt > " + path("m.fifo") + ") &").c_str()), 0);
  const auto late = run_radmatch("estimate " + path("m.fifo") + sizes);
  EXPECT_EQ(late.exit_code, 0) << late.err;
  EXPECT_EQ(models_of(late.out), models_of(m.out));
  // The bound of a file holds for a pipe.
  EXPECT_EQ(bash("RADMATCH_MAX_FILE_BYTES=1000 " + radmatch + " pair <(cat " + path("good.jpg") + ") " +
                     path("good.png"),
                 &out, &err),
            2);
  EXPECT_NE(err.find("more than the limit of 1000 bytes"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // A folder walk skips a named pipe (no read, no hang).
  std::filesystem::create_directories(path("in"));
  std::filesystem::copy_file(path("good.jpg"), path("in/good.jpg"));
  ASSERT_EQ(mkfifo(path("in/pipe.jpg").c_str(), 0600), 0);
  const auto walk = run_radmatch("undistort " + path("in") + " --lambda -0.1 --out " + path("o2"));
  EXPECT_EQ(walk.exit_code, 0) << walk.err;
  EXPECT_EQ(radmatch::testing::files_under(path("o2")),
            (std::vector<std::string>{"good.jpg", "radmatch-undistort.json"}));
}

// An output folder that is a symbolic link (a scratch disk elsewhere) is followed; one that
// resolves into the input tree is refused naming --out, before anything is written there (it
// once wrote the top folder's outputs among sub/'s inputs and skipped those).
TEST_F(CliHostileFiles, ALinkedOutputFolderIsFollowedUnlessItLeadsIntoTheInputs) {
  namespace fs = std::filesystem;
  fs::create_directories(path("in/sub"));
  fs::copy_file(path("good.jpg"), path("in/a.jpg"));
  fs::copy_file(path("good.png"), path("in/sub/b.png"));
  fs::create_directories(path("scratch"));
  fs::create_directory_symlink(path("scratch"), path("link"));
  const auto r = run_radmatch("undistort " + shell_quote(path("in")) + " -r --lambda -0.1 --out " + shell_quote(path("link")));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(radmatch::testing::files_under(path("scratch")),
            (std::vector<std::string>{"a.jpg", "radmatch-undistort.json", "sub/b.png"}));
  fs::create_directory_symlink(path("in/sub"), path("into"));
  const auto into = run_radmatch("undistort " + shell_quote(path("in")) + " -r --lambda -0.1 --out " + shell_quote(path("into")));
  EXPECT_EQ(into.exit_code, 2) << into.err;
  EXPECT_EQ(into.err.rfind("radmatch: --out " + path("into") + ": ", 0), 0u) << into.err;
  EXPECT_NE(into.err.find("inside the input folder"), std::string::npos) << into.err;
  EXPECT_EQ(std::count(into.err.begin(), into.err.end(), '\n'), 1) << into.err;
  EXPECT_EQ(radmatch::testing::files_under(path("in")), (std::vector<std::string>{"a.jpg", "sub/b.png"}));
}

TEST_F(CliHostileFiles, FoldersGivenAsInputFilesAreBadInputNamingThem) {
  const std::string folder = path("a-folder");
  std::filesystem::create_directories(folder);
  for (const std::string& args : {"estimate " + shell_quote(folder) + " --size1 100x100 --size2 100x100",
                                  "rank --pairs " + shell_quote(folder),
                                  "estimate " + shell_quote(path("m.txt")) + " --image1 " + shell_quote(folder) +
                                      " --size2 100x100",
                                  "undistort " + shell_quote(path("good.jpg")) + " --from " + shell_quote(folder) +
                                      " --out " + shell_quote(path("o2"))}) {
    std::ofstream(path("m.txt")) << "1 2 3 4\n";
    const auto r = run_radmatch(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(folder + ": is a folder"), std::string::npos) << args << ": " << r.err;
  }
}

}  // namespace
