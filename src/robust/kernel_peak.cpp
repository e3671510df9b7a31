#include "robust/kernel_peak.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace radmatch {
namespace {

std::vector<double> gaussian_taps(double sigma_cells) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_cells));
  std::vector<double> taps(2 * radius + 1);
  for (int k = -radius; k <= radius; ++k) taps[k + radius] = std::exp(-0.5 * k * k / (sigma_cells * sigma_cells));
  return taps;
}

// One pass of a 1-D convolution along a strided line of a grid (zero outside).
void convolve_line(const double* in, double* out, int n, int stride, const std::vector<double>& taps) {
  const int radius = static_cast<int>(taps.size() / 2);
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int k = std::max(-radius, -i); k <= std::min(radius, n - 1 - i); ++k) acc += taps[k + radius] * in[(i + k) * stride];
    out[i * stride] = acc;
  }
}

// Mean shift with the Gaussian kernel from `start` to the local density maximum.
template <typename Vote, typename Dist2, typename Accum>
KernelPeak mean_shift(std::span<const Vote> votes, Eigen::Vector2d start, double h, Dist2 dist2, Accum accum) {
  Eigen::Vector2d x = start;
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector2d num = Eigen::Vector2d::Zero();
    double den = 0.0;
    for (const Vote& v : votes) {
      const double w = std::exp(-0.5 * dist2(v, x) / (h * h));
      num += w * accum(v);
      den += w;
    }
    if (!(den > 0.0)) break;
    const Eigen::Vector2d next = num / den;
    const bool done = (next - x).norm() < 1e-9 * h;
    x = next;
    if (done) break;
  }
  KernelPeak peak;
  peak.lambda = x;
  double den = 0.0, var = 0.0;
  for (const Vote& v : votes) {
    const double d2 = dist2(v, x);
    const double w = std::exp(-0.5 * d2 / (h * h));
    den += w;
    var += w * d2;
    if (d2 <= 9.0 * h * h) ++peak.votes;
  }
  peak.spread = den > 0.0 ? std::sqrt(var / den) : 0.0;
  return peak;
}

}  // namespace

std::optional<KernelPeak> kernel_peak_1d(std::span<const double> votes, double h, double lo, double hi) {
  const double cell = h / 4.0;
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / cell)) + 1);
  std::vector<double> grid(n, 0.0), smooth(n, 0.0);
  std::vector<double> kept;
  for (double v : votes) {
    if (!(v >= lo && v <= hi)) continue;
    kept.push_back(v);
    grid[std::min(n - 1, static_cast<int>(std::lround((v - lo) / cell)))] += 1.0;
  }
  if (kept.empty()) return std::nullopt;
  convolve_line(grid.data(), smooth.data(), n, 1, gaussian_taps(4.0));
  const int best = static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  const double start = lo + best * cell;
  return mean_shift<double>(
      kept, Eigen::Vector2d(start, start), h, [](double v, const Eigen::Vector2d& x) { return (v - x.x()) * (v - x.x()); },
      [](double v) { return Eigen::Vector2d(v, v); });
}

std::optional<KernelPeak> kernel_peak_2d(std::span<const Eigen::Vector2d> votes, double h, double lo, double hi) {
  const double cell = h / 2.0;
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / cell)) + 1);
  std::vector<double> grid(static_cast<size_t>(n) * n, 0.0), tmp(grid.size(), 0.0);
  std::vector<Eigen::Vector2d> kept;
  for (const auto& v : votes) {
    if (!(v.x() >= lo && v.x() <= hi && v.y() >= lo && v.y() <= hi)) continue;
    kept.push_back(v);
    const int i = std::min(n - 1, static_cast<int>(std::lround((v.x() - lo) / cell)));
    const int j = std::min(n - 1, static_cast<int>(std::lround((v.y() - lo) / cell)));
    grid[static_cast<size_t>(i) * n + j] += 1.0;
  }
  if (kept.empty()) return std::nullopt;
  const auto taps = gaussian_taps(2.0);
  for (int i = 0; i < n; ++i) convolve_line(&grid[static_cast<size_t>(i) * n], &tmp[static_cast<size_t>(i) * n], n, 1, taps);
  for (int j = 0; j < n; ++j) convolve_line(&tmp[j], &grid[j], n, n, taps);
  const size_t best = static_cast<size_t>(std::max_element(grid.begin(), grid.end()) - grid.begin());
  const Eigen::Vector2d start(lo + static_cast<double>(best / n) * cell, lo + static_cast<double>(best % n) * cell);
  return mean_shift<Eigen::Vector2d>(
      kept, start, h, [](const Eigen::Vector2d& v, const Eigen::Vector2d& x) { return (v - x).squaredNorm(); },
      [](const Eigen::Vector2d& v) { return v; });
}

}  // namespace radmatch
