#include "features/draw_matches.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace radmatch {

cv::Mat draw_matches(const cv::Mat& image1, const cv::Mat& image2, const std::vector<DrawnMatch>& matches,
                     int max_width, int max_lines) {
  CV_Assert(image1.type() == CV_8UC3 && image2.type() == CV_8UC3);
  const int w = image1.cols + image2.cols, h = std::max(image1.rows, image2.rows);
  cv::Mat canvas(h, w, CV_8UC3, cv::Scalar::all(0));
  image1.copyTo(canvas(cv::Rect(0, 0, image1.cols, image1.rows)));
  image2.copyTo(canvas(cv::Rect(image1.cols, 0, image2.cols, image2.rows)));
  const double f = w > max_width ? static_cast<double>(max_width) / w : 1.0;
  if (f < 1.0) cv::resize(canvas, canvas, cv::Size(), f, f, cv::INTER_AREA);
  // Dim the photos a little so the lines stand out.
  canvas.convertTo(canvas, -1, 0.75, 0);
  const int shift = 4;  // sub-pixel drawing: coordinates × 16
  auto pt = [&](const Eigen::Vector2d& p, double dx) {
    return cv::Point(static_cast<int>((p.x() + dx) * f * (1 << shift)), static_cast<int>(p.y() * f * (1 << shift)));
  };
  const cv::Scalar red(40, 40, 230), green(60, 220, 60);
  // Hundreds of crossing lines hide the pictures: draw at most max_lines of each kind,
  // evenly spread over the list.
  size_t counts[2] = {0, 0};
  for (const auto& m : matches) ++counts[m.inlier];
  for (int pass = 0; pass < 2; ++pass) {  // outliers first, inliers on top
    const size_t stride = std::max<size_t>(1, (counts[pass] + max_lines - 1) / max_lines);
    size_t k = 0;
    for (const auto& m : matches) {
      if (m.inlier != (pass == 1) || k++ % stride) continue;
      const cv::Scalar& c = m.inlier ? green : red;
      const cv::Point a = pt(m.x1, 0.0), b = pt(m.x2, image1.cols);
      cv::line(canvas, a, b, c, 1, cv::LINE_AA, shift);
      cv::circle(canvas, a, 2 << shift, c, 1, cv::LINE_AA, shift);
      cv::circle(canvas, b, 2 << shift, c, 1, cv::LINE_AA, shift);
    }
  }
  return canvas;
}

}  // namespace radmatch
