#include "support/board_views.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include "data-synth/chart.h"

namespace radmatch::testing {

std::vector<Eigen::Matrix3d> board_poses() {
  const Eigen::Vector2d c((kBoardViewWidth - 1) / 2.0, (kBoardViewHeight - 1) / 2.0);
  const double shifts[][2] = {{0, 0}, {-150, -100}, {150, -100}, {-150, 100}, {150, 100}, {0, -120}, {0, 120}, {-170, 0}};
  std::vector<Eigen::Matrix3d> poses;
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity(), C = Eigen::Matrix3d::Identity(), Cinv = Eigen::Matrix3d::Identity();
    C.topRightCorner<2, 1>() = c;
    Cinv.topRightCorner<2, 1>() = -c;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    R.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(0.2 * (k % 3) - 0.2).toRotationMatrix() * (0.75 + 0.05 * (k % 2));
    R(2, 0) = 3e-4 * ((k % 4) - 1.5);
    R(2, 1) = 2e-4 * ((k % 3) - 1.0);
    T(0, 2) = shifts[k][0];
    T(1, 2) = shifts[k][1];
    poses.push_back(T * C * R * Cinv);  // about the image centre, then shifted
  }
  return poses;
}

cv::Mat render_board_view(double lambda, const Eigen::Matrix3d& pose) {
  synth::ChartParams cp;
  cp.width = kBoardViewWidth;
  cp.height = kBoardViewHeight;
  cp.squares_x = 10;
  cp.squares_y = 7;
  cp.square_px = 30.0;
  cp.lambda = lambda;
  cp.supersample = 3;
  cp.homography = pose;
  cv::Mat blurred;
  cv::GaussianBlur(synth::render_checkerboard(cp).image, blurred, cv::Size(0, 0), 0.7);
  return blurred;
}

}  // namespace radmatch::testing
