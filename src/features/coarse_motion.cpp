#include "features/coarse_motion.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "features/motion_consensus.h"

namespace radmatch {

namespace {

// Full-resolution pixels from coarse ones, with both pixel grids' centres as OpenCV has them:
// x_full + 0.5 = s (x_coarse + 0.5), s the ratio of the sides.
cv::Matx33d coarse_to_full(const CoarseLevel& c) {
  const double sx = static_cast<double>(c.width) / c.grey.cols, sy = static_cast<double>(c.height) / c.grey.rows;
  return {sx, 0.0, 0.5 * sx - 0.5, 0.0, sy, 0.5 * sy - 0.5, 0.0, 0.0, 1.0};
}

// Every patch of A against every patch of B as one matrix product (the coarse images are
// small enough), then the mutual best pairs above the threshold.
std::vector<PutativeMatch> mutual_best(const CoarseLevel& a, const CoarseLevel& b, float threshold) {
  std::vector<PutativeMatch> out;
  std::vector<int> ia, ib;
  for (size_t i = 0; i < a.kps.size(); ++i)
    if (a.patches.valid[i]) ia.push_back(static_cast<int>(i));
  for (size_t j = 0; j < b.kps.size(); ++j)
    if (b.patches.valid[j]) ib.push_back(static_cast<int>(j));
  if (ia.empty() || ib.empty()) return out;
  const int dim = a.patches.dim;
  cv::Mat A(static_cast<int>(ia.size()), dim, CV_32F), B(static_cast<int>(ib.size()), dim, CV_32F), S;
  for (size_t r = 0; r < ia.size(); ++r) std::copy_n(a.patches.row(ia[r]), dim, A.ptr<float>(static_cast<int>(r)));
  for (size_t r = 0; r < ib.size(); ++r) std::copy_n(b.patches.row(ib[r]), dim, B.ptr<float>(static_cast<int>(r)));
  cv::gemm(A, B, 1.0, cv::noArray(), 0.0, S, cv::GEMM_2_T);
  std::vector<int> best_of_row(S.rows, -1), best_of_col(S.cols, -1);
  std::vector<float> best_col(S.cols, -2.0f);
  for (int r = 0; r < S.rows; ++r) {
    const float* s = S.ptr<float>(r);
    float best = -2.0f;
    for (int c = 0; c < S.cols; ++c) {
      if (s[c] > best) {
        best = s[c];
        best_of_row[r] = c;
      }
      if (s[c] > best_col[c]) {
        best_col[c] = s[c];
        best_of_col[c] = r;
      }
    }
  }
  for (int r = 0; r < S.rows; ++r) {
    const int c = best_of_row[r];
    if (c >= 0 && best_of_col[c] == r && S.at<float>(r, c) >= threshold) out.push_back({ia[r], ib[c], S.at<float>(r, c)});
  }
  return out;
}

}  // namespace

CoarseLevel prepare_coarse(const cv::Mat& grey, const CoarseOptions& o) {
  CV_Assert(grey.type() == CV_8UC1 && o.max_side >= 32);
  CoarseLevel c;
  c.width = grey.cols;
  c.height = grey.rows;
  while (std::max(grey.cols, grey.rows) > o.max_side * c.factor) c.factor *= 2;
  if (c.factor == 1) {
    c.grey = grey;
  } else {
    const cv::Size size(std::max(1, static_cast<int>(std::lround(static_cast<double>(grey.cols) / c.factor))),
                        std::max(1, static_cast<int>(std::lround(static_cast<double>(grey.rows) / c.factor))));
    cv::resize(grey, c.grey, size, 0, 0, cv::INTER_AREA);
  }
  HarrisOptions h;
  h.max_points = o.max_points;
  c.kps = detect_harris(c.grey, h);
  c.patches = prepare_ncc(c.grey, c.kps, NccOptions{}.patch_radius);
  return c;
}

CoarseMotion estimate_coarse_motion(const CoarseLevel& a, const CoarseLevel& b, const CoarseOptions& o) {
  CoarseMotion m;
  m.factor = a.factor;
  const std::vector<PutativeMatch> raw = mutual_best(a, b, o.threshold);
  m.matches = static_cast<int>(raw.size());
  ConsensusOptions co;
  const double side = std::max(a.grey.cols, a.grey.rows);
  co.radius = o.consensus_radius * side;
  co.tolerance = o.consensus_tolerance * side;
  const std::vector<PutativeMatch> kept = filter_by_motion_consensus(raw, a.kps, b.kps, a.grey.cols, a.grey.rows, co);
  m.anchors = static_cast<int>(kept.size());
  if (m.anchors < o.min_anchors) return m;
  const cv::Matx33d to1 = coarse_to_full(a), to2 = coarse_to_full(b);
  std::vector<cv::Point2f> c1, c2;
  for (const PutativeMatch& k : kept) {
    const Eigen::Vector2d p = a.kps[k.i1].px, q = b.kps[k.i2].px;
    c1.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    c2.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    m.field.from.emplace_back(to1(0, 0) * p.x() + to1(0, 2), to1(1, 1) * p.y() + to1(1, 2));
    m.field.to.emplace_back(to2(0, 0) * q.x() + to2(0, 2), to2(1, 1) * q.y() + to2(1, 2));
  }
  m.found = true;
  // The similarity, for the rotation and scale (coarse pixels; the shift in full ones).
  std::vector<unsigned char> mask;
  const cv::Mat S = cv::estimateAffinePartial2D(c1, c2, mask, cv::RANSAC, o.similarity_px);
  if (!S.empty()) {
    m.similarity_inliers = cv::countNonZero(mask);
    const double ca = S.at<double>(0, 0), sa = S.at<double>(1, 0);
    m.scale = std::hypot(ca, sa) * (to2(0, 0) / to1(0, 0));
    m.rotation_deg = std::atan2(sa, ca) * 180.0 / M_PI;
  }
  const Eigen::Vector2d centre(0.5 * (a.width - 1), 0.5 * (a.height - 1));
  const Eigen::Vector2d moved = m.field.predict(centre) - centre;
  m.shift_x = moved.x();
  m.shift_y = moved.y();
  return m;
}

Eigen::Matrix2d CoarseMotion::patch_warp() const {
  return found ? similarity_patch_warp(rotation_deg, scale) : Eigen::Matrix2d::Identity();
}

}  // namespace radmatch
