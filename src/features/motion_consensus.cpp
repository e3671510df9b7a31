#include "features/motion_consensus.h"

#include <algorithm>
#include <cmath>

namespace radmatch {

std::vector<PutativeMatch> filter_by_motion_consensus(const std::vector<PutativeMatch>& matches,
                                                      const std::vector<Keypoint>& k1, const std::vector<Keypoint>& k2,
                                                      int width1, int height1, const ConsensusOptions& o) {
  const double side = std::max(width1, height1);
  const double radius = o.radius > 0 ? o.radius : 0.08 * side;
  const double tol = o.tolerance > 0 ? o.tolerance : 0.025 * side;
  const size_t n = matches.size();
  std::vector<Eigen::Vector2d> p(n), d(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = k1[matches[i].i1].px;
    d[i] = k2[matches[i].i2].px - p[i];
  }
  // Matches sorted by x: each one's neighbours are within a slice of the sorted order.
  std::vector<int> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p[a].x() < p[b].x(); });
  std::vector<int> support(n, 0);
  const double r2 = radius * radius, t2 = tol * tol;
  for (size_t a = 0; a < n; ++a) {
    const int i = order[a];
    for (size_t b = a + 1; b < n && p[order[b]].x() - p[i].x() <= radius; ++b) {
      const int j = order[b];
      if ((p[j] - p[i]).squaredNorm() > r2 || (d[j] - d[i]).squaredNorm() > t2) continue;
      // Two candidates of one point (or to one point) do not vouch for each other.
      if (matches[i].i1 == matches[j].i1 || matches[i].i2 == matches[j].i2) continue;
      ++support[i];
      ++support[j];
    }
  }
  std::vector<PutativeMatch> kept;
  for (size_t i = 0; i < n; ++i)
    if (support[i] >= o.min_support) kept.push_back(matches[i]);
  return kept;
}

}  // namespace radmatch
