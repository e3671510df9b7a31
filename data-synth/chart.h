// Synthetic images for the imaging code's tests and benchmarks: a checkerboard seen through
// a division-model lens (rendered directly, by supersampling the ideal board at the undistorted
// position of every sub-pixel — independent of the remap code), a measure of how straight a
// grid of detected corners is, and smooth random textures that stand in for photographs.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "camera/division_model.h"

namespace radmatch::synth {

struct ChartParams {
  int width = 800, height = 600;
  int squares_x = 11, squares_y = 8;  // the board, centred on the distortion centre
  double square_px = 50.0;            // in the ideal image
  double lambda = 0.0;                // normalised units of the image
  std::optional<Eigen::Vector2d> center;
  int supersample = 4;                // n×n samples a pixel
  // The board's pose: a homography from the ideal image above (the board centred and square to
  // the camera) to the undistorted image, as a board turned and moved in front of the lens
  // (calibration views). None: the identity.
  std::optional<Eigen::Matrix3d> homography;
};

struct Chart {
  cv::Mat image;                                   // CV_8UC1, white around the board
  cv::Size pattern;                                // inner corners (squares − 1 each way)
  std::vector<Eigen::Vector2d> ideal_corners;      // row-major, pixels of the undistorted image (after the homography)
  std::vector<Eigen::Vector2d> distorted_corners;  // the same corners in the rendered image
  DivisionCamera camera;
};

Chart render_checkerboard(const ChartParams& params);

// RMS distance (pixels) of grid corners from the straight lines fitted (total least squares)
// to each row and each column; corners row-major with pattern.width per row.
double line_straightness_rms(const std::vector<cv::Point2f>& corners, cv::Size pattern);

// A smooth random texture with some fine grain (white noise of σ = grain × full scale), type
// CV_8UC1/3 or CV_16UC1/3.
cv::Mat render_texture(int width, int height, int type, uint64_t seed, double grain = 0.01);

}  // namespace radmatch::synth
