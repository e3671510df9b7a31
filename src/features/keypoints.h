// Interest points for correlation matching: Harris corners (OpenCV's response), local maxima
// spread over the image by a grid with a per-cell cap, refined to sub-pixel accuracy.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include <Eigen/Core>

namespace radmatch {

struct Keypoint {
  Eigen::Vector2d px;   // pixels of the image (OpenCV convention), sub-pixel
  float response = 0;   // Harris response at the detection level
};

struct HarrisOptions {
  int max_points = 2000;      // cap on the number of corners
  int grid_cells = 16;        // the longer image side is cut into this many cells (square)
  double cell_share = 2.0;    // per-cell cap = cell_share × max_points / number of cells
  double quality = 1e-4;      // response threshold relative to the image's strongest corner
  int block_size = 5;         // Harris neighbourhood (pixels)
  int nms_radius = 3;         // a corner is the maximum of its (2r+1)² neighbourhood
  int max_working_side = 1600;  // larger images are detected on a pyramid level (halved)
};

// `grey` 8-bit single channel. Sorted by decreasing response.
std::vector<Keypoint> detect_harris(const cv::Mat& grey, const HarrisOptions& options = {});

}  // namespace radmatch
