// The inner corners of a printed chessboard, for `calibrate --board`: on a folder of board
// photos, the features that a descriptor or correlation matcher cannot tell apart (every square
// looks like every other) are matched by their place on the board instead.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace radmatch {

// Inner corners along the board's two sides (a board of 10 × 7 squares has 9 × 6).
struct BoardSize {
  int columns = 0, rows = 0;
  int corners() const { return columns * rows; }
};
// "COLSxROWS", both at least 2 (e.g. "9x6"); none otherwise.
std::optional<BoardSize> parse_board_size(std::string_view text);
std::string board_size_name(BoardSize size);  // "9x6"

// The whole board's inner corners in an 8-bit grey image, row by row in OpenCV's order, in
// pixels (cv::findChessboardCorners refined by cv::cornerSubPix; where it finds no board,
// cv::findChessboardCornersSB); none when the whole board is not found. The order may be
// the board turned by 180° from one image to the next: for a planar board that is still a
// homography between the two views (a point reflection of the grid is an affine map of its
// plane), so a pair's H + λ is the same lens either way.
std::optional<std::vector<Eigen::Vector2d>> find_board_corners(const cv::Mat& grey, BoardSize size);

}  // namespace radmatch
