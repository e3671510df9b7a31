#include "support/images.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "data-synth/render.h"
#include "imaging/output_file.h"

namespace fs = std::filesystem;

namespace radmatch::testing {

void write_image(const std::string& path, const cv::Mat& image) {
  fs::create_directories(fs::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, image)) << path;
}

cv::Mat expected_warp(const cv::Mat& image, double lambda, imaging::WarpDirection direction, imaging::FitMode fit,
                      imaging::Interpolation interp) {
  imaging::WarpSpec spec;
  spec.camera = DivisionCamera::for_image(image.cols, image.rows, lambda);
  spec.direction = direction;
  spec.fit = fit;
  cv::Mat out;
  imaging::RemapTable::build(spec).apply(image, out, interp);
  return out;
}

std::vector<std::string> files_under(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file()) out.push_back(fs::relative(it->path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

bool has_temp_files(const std::string& dir) {
  for (const auto& f : files_under(dir))
    if (f.find(imaging::kTempMarker) != std::string::npos) return true;
  return false;
}

void render_scene_pair(synth::SceneType type, uint64_t seed, const std::string& path1, const std::string& path2) {
  synth::SceneParams p;
  p.scene = type;
  p.width1 = p.width2 = 400;
  p.height1 = p.height2 = 300;
  p.lambda1 = -0.2;
  p.lambda2 = -0.4;
  p.n = 0;
  p.seed = seed;
  synth::RenderOptions ro;
  ro.supersample = 2;
  const synth::RenderedScene r = synth::render_scene(synth::generate(p).truth, ro);
  cv::imwrite(path1, r.image1);
  cv::imwrite(path2, r.image2);
}

cv::Mat write_noise_image(const std::string& jpeg_path, const std::string& png_path, double blur_sigma) {
  cv::Mat im(240, 320, CV_8UC3);
  cv::randu(im, 0, 256);
  const int k = 2 * static_cast<int>(std::ceil(1.5 * blur_sigma)) + 1;
  cv::GaussianBlur(im, im, cv::Size(k, k), blur_sigma);
  if (!jpeg_path.empty()) cv::imwrite(jpeg_path, im, {cv::IMWRITE_JPEG_QUALITY, 90});
  if (!png_path.empty()) cv::imwrite(png_path, im);
  return im;
}

void write_mjpeg_video(const std::string& path, const std::vector<cv::Mat>& frames, double fps) {
  ASSERT_FALSE(frames.empty());
  cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                         frames.front().size());
  ASSERT_TRUE(writer.isOpened()) << path;
  for (const cv::Mat& f : frames) writer.write(f);
}

}  // namespace radmatch::testing
