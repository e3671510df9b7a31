// One image warped in memory, with the map of its points: what `radmatch pair
// --draw-undistorted/--undistort` shows (the same warp as `radmatch undistort`, without files).
#pragma once

#include <opencv2/core.hpp>

#include <optional>

#include <Eigen/Core>

#include "imaging/remap_table.h"

namespace radmatch::imaging {

struct WarpedImage {
  WarpSpec spec;
  OutputFrame frame;
  cv::Mat image;

  // The output pixel where source pixel `source_px` lands (nothing outside the model's domain).
  std::optional<Eigen::Vector2d> map_point(const Eigen::Vector2d& source_px) const;
};

// `image` must have the spec's size. Throws InputError when the fit's frame cannot exist.
WarpedImage warp_image(const cv::Mat& image, const WarpSpec& spec, Interpolation interp = Interpolation::Linear);

// Undistorted with every source pixel kept (fit full), or at the source frame (fit same) where
// no full canvas exists (a distortion singular inside the image).
WarpedImage undistort_whole_image(const cv::Mat& image, const DivisionCamera& camera);

}  // namespace radmatch::imaging
