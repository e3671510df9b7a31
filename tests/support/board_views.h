// Rendered chessboard calibration views for the pooled-estimate tests: a 10 × 7-square board
// (9 × 6 inner corners) moved, turned and tilted over a 640×480 image, seen through a
// division-model lens (data-synth's render_checkerboard, supersampled, slightly blurred).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

namespace radmatch::testing {

inline constexpr int kBoardViewWidth = 640, kBoardViewHeight = 480;

// Eight board poses: homographies of the ideal image (board centred, square to the camera),
// the board shifted towards the corners and edges, turned by −0.2 … 0.2 rad and tilted.
std::vector<Eigen::Matrix3d> board_poses();

// One view of the board in `pose` through a lens of `lambda` (normalised units), 8-bit grey.
cv::Mat render_board_view(double lambda, const Eigen::Matrix3d& pose);

}  // namespace radmatch::testing
