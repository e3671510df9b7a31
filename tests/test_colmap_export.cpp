// The COLMAP export checked by COLMAP itself (Debian package `colmap`; skipped where it is not
// installed): `colmap model_converter` reads the exported cameras.txt as part of a sparse
// model and writes back the same camera, and `colmap image_undistorter` undistorts an image
// with it exactly as the division model says — its output, resampled from the input through
// radmatch's own model, agrees pixel for pixel, and a λ 0.02 off does not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "camera/division_model.h"
#include "support/run.h"

namespace fs = std::filesystem;
using namespace radmatch;
using namespace radmatch::testing;

namespace {

bool have_colmap() { return std::system("command -v colmap >/dev/null 2>&1") == 0; }

int run_colmap(const std::string& args) {
  return std::system(("colmap " + args + " >/dev/null 2>&1").c_str());
}

// The data line of a cameras.txt: model, width, height, params.
struct ColmapCamera {
  std::string model;
  int width = 0, height = 0;
  std::vector<double> params;
};
ColmapCamera read_camera(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  ColmapCamera c;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    int id = 0;
    f >> id >> c.model >> c.width >> c.height;
    for (double v; f >> v;) c.params.push_back(v);
  }
  return c;
}

// Mean |COLMAP's undistorted image − the input resampled at the distorted position of each
// output pixel under the division model with `lambda`|, over output pixels whose source lies
// 3 px inside the input.
double mean_difference(const cv::Mat& input, const cv::Mat& colmap_out, const ColmapCamera& out_cam, double lambda) {
  const DivisionCamera cam = DivisionCamera::for_image(input.cols, input.rows, lambda);
  const double f = out_cam.params[0], cx = out_cam.params[2] - 0.5, cy = out_cam.params[3] - 0.5;
  cv::Mat mapx(colmap_out.size(), CV_32F), mapy(colmap_out.size(), CV_32F);
  for (int y = 0; y < colmap_out.rows; ++y)
    for (int x = 0; x < colmap_out.cols; ++x) {
      // The export's focal length is the nominal s: an ideal pixel is c + s·p_n.
      const Eigen::Vector2d ideal = cam.center + cam.scale * Eigen::Vector2d((x - cx) / f, (y - cy) / f);
      const auto d = cam.distort_px(ideal);
      mapx.at<float>(y, x) = d ? static_cast<float>(d->x()) : -100.f;
      mapy.at<float>(y, x) = d ? static_cast<float>(d->y()) : -100.f;
    }
  cv::Mat ours;
  cv::remap(input, ours, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(-1));
  double sum = 0;
  long n = 0;
  for (int y = 0; y < colmap_out.rows; ++y)
    for (int x = 0; x < colmap_out.cols; ++x) {
      const float sx = mapx.at<float>(y, x), sy = mapy.at<float>(y, x);
      if (sx < 3 || sy < 3 || sx > input.cols - 4 || sy > input.rows - 4) continue;
      sum += std::abs(static_cast<double>(ours.at<uchar>(y, x)) - colmap_out.at<uchar>(y, x));
      ++n;
    }
  return n > 0 ? sum / n : 1e9;
}

}  // namespace

TEST(ColmapExport, ColmapReadsAndUndistortsAsTheDivisionModel) {
  if (!have_colmap()) GTEST_SKIP() << "colmap is not installed (Debian package colmap): the COLMAP reader check is skipped";
  const std::string dir = make_temp_dir();
  fs::create_directories(dir + "/sparse");
  fs::create_directories(dir + "/images");
  auto q = [&](const std::string& name) { return shell_quote(dir + "/" + name); };
  const double lambda = -0.3;
  RunResult r = run_radmatch("synth --render --scene plane --lambda1 -0.3 --lambda2 -0.3 --size1 600x450 --size2 600x450 "
                             "--seed 3 --out " + q("scene"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::copy_file(dir + "/scene/image1.png", dir + "/images/a.png");
  r = run_radmatch("undistort --lambda -0.3 --size 600x450 --export-colmap " + q("sparse/cameras.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ofstream(dir + "/sparse/images.txt") << "1 1 0 0 0 0 0 0 1 a.png\n\n";
  std::ofstream(dir + "/sparse/points3D.txt") << "";
  const ColmapCamera written = read_camera(dir + "/sparse/cameras.txt");
  ASSERT_EQ(written.model, "FULL_OPENCV");
  ASSERT_EQ(written.params.size(), 12u);

  // COLMAP reads the model and writes the same camera back.
  fs::create_directories(dir + "/converted");
  ASSERT_EQ(run_colmap("model_converter --input_path " + q("sparse") + " --output_path " + q("converted") +
                       " --output_type TXT"),
            0);
  const ColmapCamera back = read_camera(dir + "/converted/cameras.txt");
  EXPECT_EQ(back.model, "FULL_OPENCV");
  EXPECT_EQ(back.width, 600);
  ASSERT_EQ(back.params.size(), 12u);
  for (size_t i = 0; i < 12; ++i) EXPECT_NEAR(back.params[i], written.params[i], 1e-9 * (1 + std::abs(written.params[i])));

  // COLMAP undistorts the image with it: the division model says the same.
  ASSERT_EQ(run_colmap("image_undistorter --image_path " + q("images") + " --input_path " + q("sparse") +
                       " --output_path " + q("undistorted") + " --output_type COLMAP"),
            0);
  fs::create_directories(dir + "/undistorted/txt");
  ASSERT_EQ(run_colmap("model_converter --input_path " + q("undistorted/sparse") + " --output_path " +
                       q("undistorted/txt") + " --output_type TXT"),
            0);
  const ColmapCamera pinhole = read_camera(dir + "/undistorted/txt/cameras.txt");
  ASSERT_EQ(pinhole.model, "PINHOLE");
  cv::Mat input = cv::imread(dir + "/images/a.png", cv::IMREAD_GRAYSCALE);
  cv::Mat colmap_out = cv::imread(dir + "/undistorted/images/a.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(input.empty());
  ASSERT_FALSE(colmap_out.empty());
  const double same = mean_difference(input, colmap_out, pinhole, lambda);
  const double off = mean_difference(input, colmap_out, pinhole, lambda + 0.02);
  std::printf("mean |COLMAP - division model| %.3f grey levels; with lambda 0.02 off %.3f\n", same, off);
  EXPECT_LT(same, 1.5);
  EXPECT_GT(off, 2.0 * same);
  fs::remove_all(dir);
}
