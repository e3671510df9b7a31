#include "camera/division_model.h"

#include <algorithm>
#include <cmath>

namespace radmatch {
namespace {

// 1 + λr² for an undistortable radius, or nothing (singular radius for λ < 0, fold for λ > 0).
std::optional<double> undistort_denominator(double r2, double lambda) {
  const double d = 1.0 + lambda * r2;
  if (!(d > 0.0)) return std::nullopt;
  if (lambda > 0.0 && lambda * r2 > 1.0) return std::nullopt;
  return d;
}

// Discriminant 1 − 4λr_p² of the distortion quadratic, or nothing where no real root exists.
std::optional<double> distort_root(double rp2, double lambda) {
  const double disc = 1.0 - 4.0 * lambda * rp2;
  if (!(disc >= 0.0)) return std::nullopt;
  return std::sqrt(disc);
}

}  // namespace

std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& x_n, double lambda) {
  const auto d = undistort_denominator(x_n.squaredNorm(), lambda);
  if (!d) return std::nullopt;
  return x_n / *d;
}

std::optional<Eigen::Vector2d> distort(const Eigen::Vector2d& p_n, double lambda) {
  // r = (1 − √(1 − 4λr_p²)) / (2λr_p), rationalised to 2r_p / (1 + √(1 − 4λr_p²)): no
  // cancellation for small λr_p, and exactly r_p at λ = 0.
  const auto root = distort_root(p_n.squaredNorm(), lambda);
  if (!root) return std::nullopt;
  return p_n * (2.0 / (1.0 + *root));
}

std::optional<Eigen::Matrix2d> undistort_jacobian(const Eigen::Vector2d& x_n, double lambda) {
  // p = x/d, d = 1 + λ|x|²:  dp/dx = (d·I − 2λ x xᵀ) / d².
  const auto d = undistort_denominator(x_n.squaredNorm(), lambda);
  if (!d) return std::nullopt;
  return (*d * Eigen::Matrix2d::Identity() - 2.0 * lambda * x_n * x_n.transpose()) / (*d * *d);
}

std::optional<Eigen::Matrix2d> distort_jacobian(const Eigen::Vector2d& p_n, double lambda) {
  // x = g(q)·p with q = |p|², g = 2/(1 + S), S = √(1 − 4λq):
  //   g'(q) = 4λ / (S (1 + S)²),  dx/dp = g·I + 2g'·p pᵀ.  Infinite at S = 0 (the fold).
  const auto root = distort_root(p_n.squaredNorm(), lambda);
  if (!root || !(*root > 0.0)) return std::nullopt;
  const double S = *root;
  const double g = 2.0 / (1.0 + S);
  const double dg = 4.0 * lambda / (S * (1.0 + S) * (1.0 + S));
  return g * Eigen::Matrix2d::Identity() + 2.0 * dg * p_n * p_n.transpose();
}

namespace {
template <typename Map>
int map_points(std::span<const Eigen::Vector2d> in, std::span<Eigen::Vector2d> out,
               std::span<bool> valid, Map&& map) {
  const size_t n = std::min({in.size(), out.size(), valid.size()});
  int count = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto y = map(in[i]);
    valid[i] = y.has_value();
    if (y) {
      out[i] = *y;
      ++count;
    }
  }
  return count;
}
}  // namespace

int undistort(std::span<const Eigen::Vector2d> x_n, double lambda, std::span<Eigen::Vector2d> out,
              std::span<bool> valid) {
  return map_points(x_n, out, valid, [lambda](const Eigen::Vector2d& x) { return undistort(x, lambda); });
}

int distort(std::span<const Eigen::Vector2d> p_n, double lambda, std::span<Eigen::Vector2d> out,
            std::span<bool> valid) {
  return map_points(p_n, out, valid, [lambda](const Eigen::Vector2d& p) { return distort(p, lambda); });
}

DivisionCamera DivisionCamera::for_image(int width, int height, double lambda,
                                         std::optional<Eigen::Vector2d> center) {
  DivisionCamera cam;
  static_cast<ImageFrame&>(cam) = ImageFrame::for_image(width, height, center);
  cam.lambda = lambda;
  return cam;
}

std::optional<Eigen::Vector2d> DivisionCamera::undistort_px(const Eigen::Vector2d& px) const {
  const auto p = undistort(normalize(px), lambda);
  if (!p) return std::nullopt;
  return denormalize(*p);
}

std::optional<Eigen::Vector2d> DivisionCamera::distort_px(const Eigen::Vector2d& px) const {
  const auto x = distort(normalize(px), lambda);
  if (!x) return std::nullopt;
  return denormalize(*x);
}

}  // namespace radmatch
