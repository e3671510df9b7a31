#include "data-synth/chart.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace radmatch::synth {

Chart render_checkerboard(const ChartParams& p) {
  Chart chart;
  chart.camera = DivisionCamera::for_image(p.width, p.height, p.lambda, p.center);
  const DivisionCamera& cam = chart.camera;
  const double x0 = cam.center.x() - 0.5 * p.squares_x * p.square_px;
  const double y0 = cam.center.y() - 0.5 * p.squares_y * p.square_px;
  const Eigen::Matrix3d H = p.homography.value_or(Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d Hinv = H.inverse();
  auto ideal_value = [&](const Eigen::Vector2d& undistorted) {
    const Eigen::Vector3d b = Hinv * undistorted.homogeneous();
    if (!(b.z() > 0)) return 1.0;  // behind the board's plane
    const Eigen::Vector2d q = b.hnormalized();
    const double u = (q.x() - x0) / p.square_px, v = (q.y() - y0) / p.square_px;
    if (u < 0 || v < 0 || u >= p.squares_x || v >= p.squares_y) return 1.0;
    return ((static_cast<int>(u) + static_cast<int>(v)) % 2 == 0) ? 0.0 : 1.0;
  };
  chart.image.create(p.height, p.width, CV_8UC1);
  const int n = std::max(1, p.supersample);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      double sum = 0.0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector2d sub(x + (i + 0.5) / n - 0.5, y + (j + 0.5) / n - 0.5);
          const auto ideal = cam.undistort_px(sub);
          sum += ideal ? ideal_value(*ideal) : 0.5;
        }
      chart.image.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(255.0 * sum / (n * n));
    }
  chart.pattern = cv::Size(p.squares_x - 1, p.squares_y - 1);
  for (int j = 1; j < p.squares_y; ++j)
    for (int i = 1; i < p.squares_x; ++i) {
      const Eigen::Vector2d ideal = (H * Eigen::Vector3d(x0 + i * p.square_px, y0 + j * p.square_px, 1.0)).hnormalized();
      chart.ideal_corners.push_back(ideal);
      chart.distorted_corners.push_back(cam.distort_px(ideal).value_or(Eigen::Vector2d(NAN, NAN)));
    }
  return chart;
}

namespace {

// Perpendicular distances² of points from their total-least-squares line.
double line_residual2(const std::vector<Eigen::Vector2d>& pts, int* count) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : pts) mean += q;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : pts) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d normal = eig.eigenvectors().col(0);  // smallest eigenvalue
  double sum = 0.0;
  for (const auto& q : pts) sum += std::pow(normal.dot(q - mean), 2);
  *count += static_cast<int>(pts.size());
  return sum;
}

}  // namespace

double line_straightness_rms(const std::vector<cv::Point2f>& corners, cv::Size pattern) {
  if (static_cast<int>(corners.size()) != pattern.area() || pattern.width < 3 || pattern.height < 3) return NAN;
  double sum = 0.0;
  int count = 0;
  auto at = [&](int i, int j) { return Eigen::Vector2d(corners[j * pattern.width + i].x, corners[j * pattern.width + i].y); };
  for (int j = 0; j < pattern.height; ++j) {
    std::vector<Eigen::Vector2d> row;
    for (int i = 0; i < pattern.width; ++i) row.push_back(at(i, j));
    sum += line_residual2(row, &count);
  }
  for (int i = 0; i < pattern.width; ++i) {
    std::vector<Eigen::Vector2d> col;
    for (int j = 0; j < pattern.height; ++j) col.push_back(at(i, j));
    sum += line_residual2(col, &count);
  }
  return std::sqrt(sum / count);
}

cv::Mat render_texture(int width, int height, int type, uint64_t seed, double grain) {
  cv::RNG rng(seed);
  const int channels = CV_MAT_CN(type);
  const bool deep = CV_MAT_DEPTH(type) == CV_16U;
  const int ft = CV_32FC(channels);
  cv::Mat acc = cv::Mat::zeros(height, width, ft);
  // Blobs at three scales and a fine grain, like a photograph's mix of shapes and noise.
  const double amplitude[] = {0.45, 0.3, 0.15};
  const int cell[] = {64, 16, 4};
  for (int k = 0; k < 3; ++k) {
    cv::Mat coarse(std::max(2, height / cell[k]), std::max(2, width / cell[k]), ft);
    rng.fill(coarse, cv::RNG::UNIFORM, cv::Scalar::all(-1), cv::Scalar::all(1));
    cv::Mat up;
    cv::resize(coarse, up, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
    acc += amplitude[k] * up;
  }
  const double full = deep ? 65535.0 : 255.0;
  const double to_pixels = 0.5 * full * 0.9;
  if (grain > 0) {
    cv::Mat noise(height, width, ft);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(grain * full / to_pixels));
    acc += noise;
  }
  cv::Mat out;
  acc.convertTo(out, type, to_pixels, 0.5 * full);
  return out;
}

}  // namespace radmatch::synth
