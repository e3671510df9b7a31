#include "pipeline/degenerate_points.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>

namespace radmatch {
namespace {

// The RMS distances of the points (`indices` of `x`, all of them when null) from their centroid
// along the spread's two principal axes, in pixels: (along the best line, across it).
Eigen::Vector2d principal_spread(const std::vector<Eigen::Vector2d>& x, const std::vector<int>* indices, double scale) {
  const int n = indices ? static_cast<int>(indices->size()) : static_cast<int>(x.size());
  auto at = [&](int k) -> const Eigen::Vector2d& { return indices ? x[(*indices)[k]] : x[k]; };
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) mean += at(k);
  mean /= n;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d d = (at(k) - mean) * scale;
    cov += d * d.transpose();
  }
  cov /= n;
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov, Eigen::EigenvaluesOnly).eigenvalues();
  return {std::sqrt(std::max(ev.y(), 0.0)), std::sqrt(std::max(ev.x(), 0.0))};  // ascending eigenvalues
}

std::optional<std::string> degenerate(const TwoViewData& data, const std::vector<int>* indices, double threshold_px,
                                      const std::string& what) {
  if ((indices ? static_cast<int>(indices->size()) : data.size()) == 0) return std::nullopt;
  for (int image = 1; image <= 2; ++image) {
    const Eigen::Vector2d spread =
        image == 1 ? principal_spread(data.x1, indices, data.s1) : principal_spread(data.x2, indices, data.s2);
    char why[240];
    if (spread.x() <= threshold_px)
      std::snprintf(why, sizeof why, "%s lie within %.2f px RMS of one point in image %d", what.c_str(), spread.x(),
                    image);
    else if (spread.y() <= threshold_px)
      std::snprintf(why, sizeof why, "%s lie on one line in image %d (%.2f px RMS off it)", what.c_str(), image,
                    spread.y());
    else
      continue;
    char threshold[32];
    std::snprintf(threshold, sizeof threshold, "%g", threshold_px);
    return std::string(why) + ", within the " + threshold + " px threshold: they cannot determine a model";
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> degenerate_points(const TwoViewData& data, double threshold_px, const std::string& what) {
  return degenerate(data, nullptr, threshold_px, what);
}

std::optional<std::string> degenerate_points(const TwoViewData& data, const std::vector<int>& indices,
                                             double threshold_px, const std::string& what) {
  return degenerate(data, &indices, threshold_px, what);
}

}  // namespace radmatch
