#include "features/keypoints.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace radmatch {

std::vector<Keypoint> detect_harris(const cv::Mat& grey, const HarrisOptions& o) {
  CV_Assert(grey.type() == CV_8UC1);
  std::vector<Keypoint> out;
  if (grey.empty() || o.max_points <= 0) return out;
  cv::Mat work = grey;
  int level = 0;
  while (std::max(work.cols, work.rows) > o.max_working_side) {
    cv::Mat down;
    cv::pyrDown(work, down);
    work = down;
    ++level;
  }
  const int margin = o.block_size / 2 + o.nms_radius + 1;
  if (work.cols <= 2 * margin || work.rows <= 2 * margin) return out;

  cv::Mat resp, dil;
  cv::cornerHarris(work, resp, o.block_size, 3, 0.04);
  double maxv = 0.0;
  cv::minMaxLoc(resp, nullptr, &maxv);
  if (!(maxv > 0.0)) return out;  // uniform image: no corner anywhere
  const float thr = static_cast<float>(o.quality * maxv);
  cv::dilate(resp, dil, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * o.nms_radius + 1, 2 * o.nms_radius + 1)));

  // Local maxima, bucketed by grid cell; each cell keeps its strongest few.
  const int cell = std::max(8, static_cast<int>(std::ceil(std::max(work.cols, work.rows) / double(o.grid_cells))));
  const int ncx = (work.cols + cell - 1) / cell, ncy = (work.rows + cell - 1) / cell;
  const size_t cap = std::max<size_t>(1, static_cast<size_t>(std::ceil(o.cell_share * o.max_points / (ncx * ncy))));
  struct Cand {
    float r;
    int x, y;
  };
  std::vector<std::vector<Cand>> cells(ncx * ncy);
  for (int y = margin; y < work.rows - margin; ++y) {
    const float* rr = resp.ptr<float>(y);
    const float* dd = dil.ptr<float>(y);
    for (int x = margin; x < work.cols - margin; ++x)
      if (rr[x] >= thr && rr[x] >= dd[x]) cells[(y / cell) * ncx + x / cell].push_back({rr[x], x, y});
  }
  std::vector<Cand> all;
  auto stronger = [](const Cand& a, const Cand& b) { return a.r > b.r; };
  for (auto& c : cells) {
    if (c.size() > cap) {
      std::nth_element(c.begin(), c.begin() + cap, c.end(), stronger);
      c.resize(cap);
    }
    all.insert(all.end(), c.begin(), c.end());
  }
  std::sort(all.begin(), all.end(), stronger);
  if (all.size() > static_cast<size_t>(o.max_points)) all.resize(o.max_points);
  if (all.empty()) return out;

  std::vector<cv::Point2f> pts;
  pts.reserve(all.size());
  for (const auto& c : all) pts.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
  cv::cornerSubPix(work, pts, cv::Size(2, 2), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
  const double f = std::ldexp(1.0, level);
  out.reserve(all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    // The refinement can wander off a weak corner: keep it only near where it was found.
    if (std::abs(pts[i].x - all[i].x) > 1.5f || std::abs(pts[i].y - all[i].y) > 1.5f) continue;
    Keypoint k;
    k.px = Eigen::Vector2d((pts[i].x + 0.5) * f - 0.5, (pts[i].y + 0.5) * f - 0.5);  // level → full pixels
    k.response = all[i].r;
    out.push_back(k);
  }
  return out;
}

}  // namespace radmatch
