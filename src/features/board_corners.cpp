#include "features/board_corners.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include <charconv>
#include <cmath>

namespace radmatch {

std::optional<BoardSize> parse_board_size(std::string_view text) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string_view::npos) return std::nullopt;
  BoardSize b;
  const std::string_view c = text.substr(0, x), r = text.substr(x + 1);
  const auto pc = std::from_chars(c.data(), c.data() + c.size(), b.columns);
  const auto pr = std::from_chars(r.data(), r.data() + r.size(), b.rows);
  if (pc.ec != std::errc() || pc.ptr != c.data() + c.size() || pr.ec != std::errc() || pr.ptr != r.data() + r.size())
    return std::nullopt;
  if (b.columns < 2 || b.rows < 2 || b.columns > 1000 || b.rows > 1000) return std::nullopt;
  return b;
}

std::string board_size_name(BoardSize size) { return std::to_string(size.columns) + "x" + std::to_string(size.rows); }

namespace {

// The median distance between neighbouring corners along the rows, in pixels.
double median_spacing(const std::vector<cv::Point2f>& corners, BoardSize size) {
  std::vector<double> d;
  for (int r = 0; r < size.rows; ++r)
    for (int c = 0; c + 1 < size.columns; ++c) {
      const cv::Point2f a = corners[r * size.columns + c], b = corners[r * size.columns + c + 1];
      d.push_back(std::hypot(a.x - b.x, a.y - b.y));
    }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace

std::optional<std::vector<Eigen::Vector2d>> find_board_corners(const cv::Mat& grey, BoardSize size) {
  if (grey.empty() || grey.type() != CV_8UC1 || size.corners() <= 0) return std::nullopt;
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(size.columns, size.rows);
  if (cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE) &&
      static_cast<int>(corners.size()) == size.corners()) {
    // Sub-pixel corners in a window of about 0.4 of a square on each side (at most 11 px): on
    // rendered boards through a λ −0.35 lens 0.03–0.12 px from the truth, where the
    // sector-based detector's own corners were 0.2–0.5 px off and biased λ by +0.045.
    const int half = std::clamp(static_cast<int>(std::lround(0.4 * median_spacing(corners, size))), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
  } else {
    // The sector-based detector finds boards the contour-based one misses (a board cut by the
    // image edge, strong blur).
    corners.clear();
    const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
    if (!cv::findChessboardCornersSB(grey, pattern, corners, flags)) return std::nullopt;
  }
  if (static_cast<int>(corners.size()) != size.corners()) return std::nullopt;
  std::vector<Eigen::Vector2d> out;
  out.reserve(corners.size());
  for (const cv::Point2f& p : corners) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y))) return std::nullopt;
    out.emplace_back(p.x, p.y);
  }
  return out;
}

}  // namespace radmatch
