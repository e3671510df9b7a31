// The baseline for `radmatch undistort` throughput: the plain OpenCV program — for every JPEG
// of a folder, cv::imread, cv::remap with a precomputed fixed-point map (one per image size,
// cv::convertMaps of float maps of the division model's inverse), cv::imwrite with the same
// JPEG quality — on N worker threads, OpenCV's own threading off. No temporary names, no checks.
//
//   bench_undistort_baseline IN_DIR OUT_DIR --lambda L [--threads N] [--quality Q]
//                            [--interp linear|cubic|lanczos]
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Maps {
  cv::Mat map1, map2;
};

// Same frame as the source: output pixel u samples the distorted image at c + s·x_n with
// x_n = p·2/(1 + √(1 − 4λ|p|²)), p = (u − c)/s (the division model's distortion).
Maps build_maps(cv::Size size, double lambda) {
  const double cx = (size.width - 1) / 2.0, cy = (size.height - 1) / 2.0, s = std::max(size.width, size.height) / 2.0;
  cv::Mat mx(size, CV_32FC1), my(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y) {
    float* px = mx.ptr<float>(y);
    float* py = my.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const double u = (x - cx) / s, v = (y - cy) / s;
      const double disc = 1.0 - 4.0 * lambda * (u * u + v * v);
      const double g = disc >= 0 ? 2.0 / (1.0 + std::sqrt(disc)) : 0.0;
      px[x] = static_cast<float>(cx + s * g * u);
      py[x] = static_cast<float>(cy + s * g * v);
    }
  }
  Maps m;
  cv::convertMaps(mx, my, m.map1, m.map2, CV_16SC2);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s IN_DIR OUT_DIR --lambda L [--threads N] [--quality Q] [--interp I]\n", argv[0]);
    return 2;
  }
  const std::string in = argv[1], out = argv[2];
  double lambda = 0;
  int threads = 1, quality = 95, interp = cv::INTER_CUBIC;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--lambda")) lambda = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--quality")) quality = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--interp"))
      interp = !std::strcmp(argv[i + 1], "linear") ? cv::INTER_LINEAR
               : !std::strcmp(argv[i + 1], "lanczos") ? cv::INTER_LANCZOS4 : cv::INTER_CUBIC;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(in))
    if (e.path().extension() == ".jpg") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  std::filesystem::create_directories(out);
  cv::setNumThreads(1);

  const auto start = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::map<std::pair<int, int>, std::shared_ptr<Maps>> maps;
  std::atomic<size_t> next{0};
  std::atomic<int> failed{0};
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < files.size();) {
      const cv::Mat src = cv::imread(in + "/" + files[i], cv::IMREAD_UNCHANGED);
      if (src.empty()) {
        ++failed;
        continue;
      }
      std::shared_ptr<Maps> m;
      {
        std::lock_guard lock(mutex);
        auto& slot = maps[{src.cols, src.rows}];
        if (!slot) slot = std::make_shared<Maps>(build_maps(src.size(), lambda));
        m = slot;
      }
      cv::Mat dst;
      cv::remap(src, dst, m->map1, m->map2, interp, cv::BORDER_REPLICATE);
      if (!cv::imwrite(out + "/" + files[i], dst, {cv::IMWRITE_JPEG_QUALITY, quality})) ++failed;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("baseline: %zu images, %d failed, %d threads, %.2f s, %.3f images/s\n", files.size(), failed.load(), threads,
              seconds, (files.size() - failed) / seconds);
  return failed ? 1 : 0;
}
