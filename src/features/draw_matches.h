// A picture of a pair's matches: the two images side by side, outliers in red, inliers in
// green (lines between the two points, dots at both ends).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include <Eigen/Core>

namespace radmatch {

struct DrawnMatch {
  Eigen::Vector2d x1, x2;  // pixels of image 1 and image 2
  bool inlier = false;
};

// Colour (BGR 8-bit) images; images wider than max_width together are scaled down; at most
// max_lines inliers and max_lines outliers are drawn (evenly thinned).
cv::Mat draw_matches(const cv::Mat& image1, const cv::Mat& image2, const std::vector<DrawnMatch>& matches,
                     int max_width = 2400, int max_lines = 120);

}  // namespace radmatch
