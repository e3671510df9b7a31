// Correspondences as the estimators see them: normalised distorted points of the two images
// (geometry/image_frame.h), with each image's scale in pixels per unit so that residuals come
// out in pixels.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace radmatch {

struct TwoViewData {
  std::vector<Eigen::Vector2d> x1, x2;
  double s1 = 1.0, s2 = 1.0;
  int size() const { return static_cast<int>(x1.size()); }
};

}  // namespace radmatch
