// calibrate on long rendered clips (data-synth/sequence.h: a camera walking forward and back
// through the room, λ −0.3, 640×480, Motion-JPEG at 30 fps): for each length, the radmatch
// executable's wall time, CPU time (user + system) and peak memory (GNU time's maximum resident
// set), per frame, and at the end the time per frame of the longest clip over the shortest's
// (1: linear), in wall time and in CPU time (which a busy machine disturbs less).
// The clip is written one frame at a time (a walk's distinct frames held, 300 of them).
// A measurement: exits 0 whatever the numbers (2 for bad usage).
//   usage: calibrate_long [FRAMES...]   (default 500 1000 2000 5000)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "data-synth/sequence.h"

namespace fs = std::filesystem;
using namespace radmatch;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The walk repeats its poses every 2 × walk_leg frames: those are rendered once (with their own
// noise) and every clip cycles through them, so that long clips cost no more to make.
std::vector<cv::Mat> render_cycle() {
  synth::SequenceParams p;
  p.motion = synth::SequenceMotion::Walk;
  // 0.1 scene units between the views calibrate keeps (every 5th at 30 fps); steps of 0.25
  // broke the general model's chain (the rotation model then kept a fifth of the observations).
  p.step = 0.02;
  p.walk_leg = 150;
  p.frames = 2 * p.walk_leg;
  p.supersample = 1;
  const synth::SequenceRenderer renderer(p);
  std::vector<cv::Mat> cycle;
  for (int k = 0; k < p.frames; ++k) cycle.push_back(renderer.frame(k));
  return cycle;
}

bool write_clip(const std::string& path, const std::vector<cv::Mat>& cycle, int frames) {
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                         cycle.front().size());
  if (!writer.isOpened()) return false;
  for (int k = 0; k < frames; ++k) writer.write(cycle[static_cast<size_t>(k) % cycle.size()]);
  return true;
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> lengths;
  for (int i = 1; i < argc; ++i) {
    const int n = std::atoi(argv[i]);
    if (n < 10) {
      std::fprintf(stderr, "calibrate_long: '%s': a clip length is at least 10 frames\n", argv[i]);
      return 2;
    }
    lengths.push_back(n);
  }
  if (lengths.empty()) lengths = {500, 1000, 2000, 5000};
  const fs::path root = fs::temp_directory_path() / "radmatch-calibrate-long";
  fs::create_directories(root);
  const std::string radmatch = std::string(RADMATCH_SOURCE_DIR) + "/build/radmatch";
  std::printf("%7s %6s %9s %10s %10s %10s %9s %8s  %s\n", "frames", "views", "write s", "calibrate s", "ms/frame",
              "CPU ms/fr", "peak MB", "lambda", "sigma / determined");
  double first_per_frame = 0, last_per_frame = 0, first_cpu = 0, last_cpu = 0;
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<cv::Mat> cycle = render_cycle();
  std::printf("rendered the walk's %zu distinct frames in %.1f s\n", cycle.size(), seconds_since(t0));
  for (int n : lengths) {
    const std::string clip = (root / ("walk-" + std::to_string(n) + ".avi")).string();
    t0 = std::chrono::steady_clock::now();
    if (!write_clip(clip, cycle, n)) {
      std::fprintf(stderr, "calibrate_long: %s: OpenCV cannot write a Motion-JPEG AVI\n", clip.c_str());
      return 2;
    }
    const double write_s = seconds_since(t0);
    const fs::path json = root / ("walk-" + std::to_string(n) + ".json"), mem = root / "time.txt";
    const std::string cmd = "/usr/bin/time -f '%M %U %S' -o '" + mem.string() + "' '" + radmatch + "' calibrate '" + clip +
                            "' --seed 1 --json '" + json.string() + "' > /dev/null 2>&1";
    const auto t1 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    const double cal_s = seconds_since(t1);
    double peak_kb = 0, user_s = 0, system_s = 0;
    if (std::sscanf(read_all(mem).c_str(), "%lf %lf %lf", &peak_kb, &user_s, &system_s) != 3) peak_kb = user_s = 0;
    const double peak_mb = peak_kb / 1024.0, cpu_per_frame = 1000.0 * (user_s + system_s) / n;
    // The report's few fields, read without a JSON library (the benchmark links none).
    const std::string report = read_all(json);
    auto field = [&](const std::string& name) -> std::string {
      const auto at = report.find("\n  \"" + name + "\":");  // top level (two spaces in)
      if (at == std::string::npos) return "?";
      const auto start = report.find_first_not_of(' ', at + name.size() + 6);
      return report.substr(start, report.find_first_of(",\n}", start) - start);
    };
    const double per_frame = 1000.0 * cal_s / n;
    if (first_per_frame == 0) first_per_frame = per_frame;
    last_per_frame = per_frame;
    if (first_cpu == 0) first_cpu = cpu_per_frame;
    last_cpu = cpu_per_frame;
    std::printf("%7d %6s %9.1f %10.1f %10.1f %10.1f %9.0f %8s  %s / %s (exit %d)\n", n, field("frames_read").c_str(),
                write_s, cal_s, per_frame, cpu_per_frame, peak_mb, field("lambda").c_str(), field("lambda_sigma").c_str(),
                field("lambda_determined").c_str(), WEXITSTATUS(rc));
    std::fflush(stdout);
  }
  std::printf("time per frame, longest clip / shortest: %.2f wall, %.2f CPU (1: linear in the number of frames)\n",
              last_per_frame / first_per_frame, first_cpu > 0 ? last_cpu / first_cpu : 0.0);
  return 0;
}
