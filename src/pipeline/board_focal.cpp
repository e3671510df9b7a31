#include "pipeline/board_focal.h"

#include <cmath>

namespace radmatch {

namespace {

// w = 1/f² by least squares over the views (all but `skip`), or none when not positive.
std::optional<double> solve_w(const std::vector<Eigen::Matrix3d>& hs, int skip) {
  double aa = 0.0, ab = 0.0;
  int used = 0;
  for (int v = 0; v < static_cast<int>(hs.size()); ++v) {
    if (v == skip) continue;
    const Eigen::Matrix3d H = hs[v] / hs[v].norm();
    const Eigen::Vector3d h1 = H.col(0), h2 = H.col(1);
    // a w + b = 0: h1ᵀωh2 = 0, then h1ᵀωh1 − h2ᵀωh2 = 0.
    const double a[2] = {h1.x() * h2.x() + h1.y() * h2.y(),
                         h1.x() * h1.x() + h1.y() * h1.y() - h2.x() * h2.x() - h2.y() * h2.y()};
    const double b[2] = {h1.z() * h2.z(), h1.z() * h1.z() - h2.z() * h2.z()};
    for (int k = 0; k < 2; ++k) {
      aa += a[k] * a[k];
      ab += a[k] * b[k];
    }
    ++used;
  }
  if (used < 2 || !(aa > 0)) return std::nullopt;
  const double w = -ab / aa;
  if (!(w > 0) || !std::isfinite(w)) return std::nullopt;
  return w;
}

}  // namespace

std::optional<BoardFocal> board_focal(const std::vector<Eigen::Matrix3d>& hs) {
  for (const Eigen::Matrix3d& H : hs)
    if (!H.allFinite() || !(H.norm() > 0)) return std::nullopt;
  const auto w = solve_w(hs, -1);
  if (!w) return std::nullopt;
  BoardFocal out;
  out.focal = 1.0 / std::sqrt(*w);
  const int n = static_cast<int>(hs.size());
  if (n >= 3) {
    // The jackknife: σ² = (n − 1)/n Σ (f₋ᵢ − f̄)²; a left-out view without a solution leaves f
    // undetermined.
    std::vector<double> f;
    for (int v = 0; v < n; ++v) {
      const auto wi = solve_w(hs, v);
      if (!wi) return out;  // sigma stays empty
      f.push_back(1.0 / std::sqrt(*wi));
    }
    double mean = 0.0;
    for (double x : f) mean += x / n;
    double sq = 0.0;
    for (double x : f) sq += (x - mean) * (x - mean);
    out.sigma = std::sqrt((n - 1.0) / n * sq);
  }
  return out;
}

}  // namespace radmatch
