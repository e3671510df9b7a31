#include "features/board_corners.h"

#include <opencv2/calib3d.hpp>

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

std::optional<std::vector<Eigen::Vector2d>> find_board_corners(const cv::Mat& grey, BoardSize size) {
  if (grey.empty() || grey.type() != CV_8UC1 || size.corners() <= 0) return std::nullopt;
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
  if (!cv::findChessboardCornersSB(grey, cv::Size(size.columns, size.rows), corners, flags)) return std::nullopt;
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
