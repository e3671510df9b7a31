// A folder of photograph-like JPEGs for the undistortion throughput benchmark: COUNT images
// in five camera sizes from 2 to 12 megapixels (smooth random texture with grain, each image
// shifted and brightened differently), written with the given JPEG quality.
//
//   bench_make_undistort_images --out DIR [--count 200] [--quality 95] [--seed 1]
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "data-synth/chart.h"

int main(int argc, char** argv) {
  std::string out;
  int count = 200, quality = 95;
  uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--count")) count = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--quality")) quality = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  if (out.empty() || count <= 0) {
    std::fprintf(stderr, "usage: %s --out DIR [--count N] [--quality Q] [--seed S]\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(out);
  // 2.0, 3.5, 6.0, 8.0 and 12.0 megapixels, 3:2 and 4:3.
  const cv::Size sizes[] = {{1728, 1152}, {2304, 1536}, {3000, 2000}, {3456, 2304}, {4000, 3000}};
  cv::Mat base[5];
  for (int k = 0; k < 5; ++k) base[k] = radmatch::synth::render_texture(sizes[k].width, sizes[k].height, CV_8UC3, seed + k, 0.01);
  cv::RNG rng(seed);
  double megapixels = 0, bytes = 0;
  for (int i = 0; i < count; ++i) {
    const int k = i % 5;
    const cv::Mat& b = base[k];
    // A different image each time: a circular shift and a brightness offset.
    const int dx = rng.uniform(0, b.cols), dy = rng.uniform(0, b.rows);
    cv::Mat im(b.size(), b.type());
    b(cv::Rect(dx, dy, b.cols - dx, b.rows - dy)).copyTo(im(cv::Rect(0, 0, b.cols - dx, b.rows - dy)));
    if (dx > 0) b(cv::Rect(0, dy, dx, b.rows - dy)).copyTo(im(cv::Rect(b.cols - dx, 0, dx, b.rows - dy)));
    if (dy > 0) b(cv::Rect(dx, 0, b.cols - dx, dy)).copyTo(im(cv::Rect(0, b.rows - dy, b.cols - dx, dy)));
    if (dx > 0 && dy > 0) b(cv::Rect(0, 0, dx, dy)).copyTo(im(cv::Rect(b.cols - dx, b.rows - dy, dx, dy)));
    im += cv::Scalar::all(rng.uniform(-20, 20));
    char name[64];
    std::snprintf(name, sizeof name, "/img%04d.jpg", i);
    const std::string path = out + name;
    if (!cv::imwrite(path, im, {cv::IMWRITE_JPEG_QUALITY, quality})) {
      std::fprintf(stderr, "%s: cannot write\n", path.c_str());
      return 3;
    }
    megapixels += im.total() / 1e6;
    bytes += static_cast<double>(std::filesystem::file_size(path));
  }
  std::printf("%d images, %.1f MP on average, %.0f MB in all -> %s\n", count, megapixels / count, bytes / 1e6, out.c_str());
  return 0;
}
