// Faults during `radmatch undistort` on folders: corrupt inputs, outputs that cannot be
// written (under a regular file, a read-only file system, a full disk), existing outputs, and
// Ctrl-C in the middle. In every case no output is half-written and no input is touched.
//
// The tests run as root, so permission bits would not stop a write: an unwritable output is
// simulated by a path under a regular file, and by tmpfs mounts (read-only, and 64 KiB for a
// full disk), which refuse root too. Mounting needs CAP_SYS_ADMIN; without it those two tests
// are skipped with the reason.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "data-synth/chart.h"
#include "imaging/image_file.h"
#include "imaging/output_file.h"
#include "support/images.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;
using imaging::WarpDirection;

namespace {

class Faults : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override {
    for (const auto& m : mounts_) ::umount2(m.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }
  std::string p(const std::string& name) const { return dir_ + "/" + name; }
  std::string q(const std::string& name) const {
    std::string s(1, '\'');
    s += p(name);
    s += '\'';
    return s;
  }
  // Mounts a tmpfs at p(name); returns the error text if that is not possible here.
  std::string mount_tmpfs(const std::string& name, const char* options, unsigned long flags) {
    fs::create_directories(p(name));
    if (::mount("tmpfs", p(name).c_str(), "tmpfs", flags | MS_NOSUID | MS_NODEV, options) != 0) return std::strerror(errno);
    mounts_.push_back(p(name));
    return "";
  }
  // n copies of one noise image (PNG compresses noise poorly: each is big).
  std::vector<cv::Mat> make_inputs(const std::string& folder, int n, int w, int h, double grain = 0.01) {
    std::vector<cv::Mat> images;
    for (int i = 0; i < n; ++i) {
      images.push_back(synth::render_texture(w, h, CV_8UC3, 100 + i, grain));
      char name[32];
      std::snprintf(name, sizeof name, "/img%03d.png", i);
      write_image(p(folder) + name, images.back());
    }
    return images;
  }
  // Every image in `out` decodes completely and holds exactly the warp of its input.
  void expect_outputs_complete(const std::string& in, const std::string& out, double lambda,
                               imaging::Interpolation interp = imaging::Interpolation::Linear) {
    for (const auto& f : files_under(p(out))) {
      if (f.find(".png") == std::string::npos) continue;
      const auto bytes = imaging::read_file_bytes(p(out) + "/" + f);
      ASSERT_TRUE(imaging::image_data_complete(bytes)) << f;
      const cv::Mat got = cv::imread(p(out) + "/" + f, cv::IMREAD_UNCHANGED);
      const cv::Mat want = expected_warp(cv::imread(p(in) + "/" + f, cv::IMREAD_UNCHANGED), lambda, WarpDirection::Undistort,
                                         imaging::FitMode::Same, interp);
      ASSERT_EQ(got.size(), want.size()) << f;
      EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << f;
    }
  }
  static int count_lines_with(const std::string& text, const std::string& needle) {
    int n = 0;
    for (size_t pos = 0; (pos = text.find(needle, pos)) != std::string::npos; pos += needle.size()) ++n;
    return n;
  }
  std::string dir_;
  std::vector<std::string> mounts_;
};

}  // namespace

TEST_F(Faults, CorruptFilesAreReportedOneLineEachAndSkipped) {
  make_inputs("in", 3, 64, 48);
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", synth::render_texture(64, 48, CV_8UC3, 1), jpeg);
  std::ofstream(p("in/cut.jpg"), std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size() / 2);
  std::ofstream(p("in/garbage.png")) << std::string(3000, 'x');
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("out") + " --lambda -0.2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(count_lines_with(r.err, "\n"), 2) << r.err;
  EXPECT_EQ(count_lines_with(r.err, "cut.jpg: truncated"), 1) << r.err;
  EXPECT_EQ(count_lines_with(r.err, "garbage.png: "), 1) << r.err;
  EXPECT_NE(r.out.find("3 done, 0 skipped, 2 failed"), std::string::npos) << r.out;
  EXPECT_EQ(files_under(p("out")),
            (std::vector<std::string>{"img000.png", "img001.png", "img002.png", "radmatch-undistort.json"}));
  expect_outputs_complete("in", "out", -0.2);
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  EXPECT_EQ(j.at("failed").size(), 2u);
}

TEST_F(Faults, OutputFolderUnderARegularFileFailsCleanly) {
  make_inputs("in", 2, 32, 24);
  std::ofstream(p("file")) << "not a folder";
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("file/out") + " --lambda -0.2");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines_with(r.err, "\n"), 1) << r.err;
  EXPECT_NE(r.err.find("file/out: cannot create the output folder"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(p("file")), "not a folder");
}

TEST_F(Faults, ReadOnlyFileSystemStopsTheRunAtTheFirstWrite) {
  make_inputs("in", 8, 32, 24);
  const std::string why = mount_tmpfs("ro", "size=64k", MS_RDONLY);
  if (!why.empty()) GTEST_SKIP() << "cannot mount a read-only tmpfs here (" << why << ")";
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("ro") + " --lambda -0.2 --jobs 2");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
  EXPECT_LE(count_lines_with(r.err, "img0"), 2) << "should stop after the images in progress:\n" << r.err;
  EXPECT_NE(r.out.find("stopped: outputs cannot be written"), std::string::npos) << r.out;
  EXPECT_TRUE(files_under(p("ro")).empty());
}

TEST_F(Faults, ExistingOutputsAreKeptUnlessOverwrite) {
  make_inputs("in", 2, 48, 32);
  ASSERT_EQ(run_radmatch("undistort " + q("in") + " --out " + q("out") + " --lambda -0.2").exit_code, 0);
  std::ofstream(p("out/img000.png")) << "the user's own file";
  auto r = run_radmatch("undistort " + q("in") + " --out " + q("out") + " --lambda -0.1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("0 done, 2 skipped, 0 failed"), std::string::npos) << r.out;
  EXPECT_EQ(read_text(p("out/img000.png")), "the user's own file");
  r = run_radmatch("undistort " + q("in") + " --out " + q("out") + " --lambda -0.2 --overwrite");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 done, 0 skipped"), std::string::npos) << r.out;
  expect_outputs_complete("in", "out", -0.2);
}

TEST_F(Faults, FullDiskFailsWithoutPartialFiles) {
  // Noise PNGs of ~20 KB: two or three fit into 64 KiB, the rest do not.
  make_inputs("in", 8, 96, 72, 0.1);
  const std::string why = mount_tmpfs("small", "size=64k", 0);
  if (!why.empty()) GTEST_SKIP() << "cannot mount a 64 KiB tmpfs here (" << why << ")";
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("small") + " --lambda -0.2 --jobs 1 --png-compression 0");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("stopped: outputs cannot be written"), std::string::npos) << r.out;
  EXPECT_FALSE(has_temp_files(p("small")));
  const auto written = files_under(p("small"));
  EXPECT_LT(written.size(), 8u);
  expect_outputs_complete("in", "small", -0.2);
}

// SIGINT in the middle: no new images are started, the ones in progress finish or remove their
// temporary files, the exit code says interrupted; a second run completes the rest.
TEST_F(Faults, CtrlCLeavesNoPartialFiles) {
  make_inputs("one", 1, 640, 480);
  fs::create_directories(p("in"));
  constexpr int kImages = 40;
  for (int i = 0; i < kImages; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "in/img%03d.png", i);
    fs::copy_file(p("one/img000.png"), p(name));
  }
  const pid_t pid = start_radmatch({"undistort", p("in"), "--out", p("out"), "--lambda", "-0.2", "--jobs", "2", "--interp",
                                    "lanczos", "--png-compression", "9"},
                                   p("stdout"), p("stderr"));
  // Wait for the first finished output, then interrupt.
  bool started = false;
  for (int k = 0; k < 4000 && !started; ++k) {
    for (const auto& f : files_under(p("out")))
      if (f.find(imaging::kTempMarker) == std::string::npos && f.find(".png") != std::string::npos) started = true;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(started) << "no output appeared";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int code = wait_radmatch(pid);
  EXPECT_EQ(code, 130) << read_text(p("stderr"));
  EXPECT_FALSE(has_temp_files(p("out")));
  std::vector<std::string> images;
  for (const auto& f : files_under(p("out")))
    if (f.find(".png") != std::string::npos) images.push_back(f);
  EXPECT_GE(images.size(), 1u);
  EXPECT_LT(images.size(), static_cast<size_t>(kImages)) << "the run finished before the interrupt";
  expect_outputs_complete("in", "out", -0.2, imaging::Interpolation::Lanczos);
  const auto j = nlohmann::json::parse(read_text(p("out/radmatch-undistort.json")));
  EXPECT_TRUE(j.at("interrupted").get<bool>());
  EXPECT_NE(read_text(p("stdout")).find("interrupted:"), std::string::npos);
  // Resuming keeps what was done and completes the rest.
  const auto r = run_radmatch("undistort " + q("in") + " --out " + q("out") + " --lambda -0.2 --interp linear");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(images.size()) + " skipped"), std::string::npos) << r.out;
  EXPECT_EQ(files_under(p("out")).size(), static_cast<size_t>(kImages) + 1);
}

// A second Ctrl-C aborts at once: the registered temporary files are removed before exiting.
TEST_F(Faults, SecondCtrlCAbortsAtOnceWithoutPartialFiles) {
  make_inputs("one", 1, 640, 480);
  fs::create_directories(p("in"));
  for (int i = 0; i < 40; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "in/img%03d.png", i);
    fs::copy_file(p("one/img000.png"), p(name));
  }
  const pid_t pid = start_radmatch({"undistort", p("in"), "--out", p("out"), "--lambda", "-0.2", "--jobs", "2", "--interp",
                                    "lanczos", "--png-compression", "9"},
                                   p("stdout"), p("stderr"));
  bool started = false;
  for (int k = 0; k < 4000 && !started; ++k) {
    started = !files_under(p("out")).empty();  // the first temporary file or output
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(started);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGINT);
  EXPECT_EQ(wait_radmatch(pid), 130);
  EXPECT_FALSE(has_temp_files(p("out")));
  expect_outputs_complete("in", "out", -0.2, imaging::Interpolation::Lanczos);
}
