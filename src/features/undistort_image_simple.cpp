#include "features/undistort_image_simple.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace radmatch {

std::optional<Eigen::Vector2d> SimpleUndistortion::map_point(const Eigen::Vector2d& px) const {
  const auto p = undistort(camera.normalize(px), camera.lambda);
  if (!p) return std::nullopt;
  return camera.denormalize(*p / magnification);
}

SimpleUndistortion undistort_image_simple(const cv::Mat& image, const DivisionCamera& camera) {
  SimpleUndistortion u;
  u.camera = camera;
  double rc2 = 0.0;
  for (double x : {0.0, image.cols - 1.0})
    for (double y : {0.0, image.rows - 1.0}) rc2 = std::max(rc2, camera.normalize(Eigen::Vector2d(x, y)).squaredNorm());
  const double d = 1.0 + camera.lambda * rc2;
  u.magnification = d > 1e-6 ? 1.0 / d : 1.0;  // beyond the model's domain: no rescaling
  cv::Mat mapx(image.rows, image.cols, CV_32F), mapy(image.rows, image.cols, CV_32F);
  cv::parallel_for_(cv::Range(0, image.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* mx = mapx.ptr<float>(y);
      float* my = mapy.ptr<float>(y);
      for (int x = 0; x < image.cols; ++x) {
        const Eigen::Vector2d p = u.magnification * camera.normalize(Eigen::Vector2d(x, y));
        const auto xn = distort(p, camera.lambda);
        const Eigen::Vector2d src = xn ? camera.denormalize(*xn) : Eigen::Vector2d(-1e6, -1e6);
        mx[x] = static_cast<float>(src.x());
        my[x] = static_cast<float>(src.y());
      }
    }
  });
  cv::remap(image, u.image, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return u;
}

}  // namespace radmatch
