#include "support/stereo_rig.h"

#include <cmath>
#include <optional>
#include <random>

namespace radmatch::testing {
namespace {

// The distorted pixel of the pinhole point (x, y) (z = 1) through camera c, none outside the model's domain.
std::optional<Eigen::Vector2d> project(const RigCamera& c, double x, double y, double s) {
  if (c.radtan) {
    const double r2 = x * x + y * y, radial = 1 + c.k1 * r2 + c.k2 * r2 * r2;
    return c.principal + c.focal_px * radial * Eigen::Vector2d(x, y);
  }
  // Division model: the undistorted p_n = x_n / (1 + λ|x_n|²) with p_n = f (x, y) / s; along the
  // ray |x_n| = r solves λ p r² − r + p = 0, r = (1 − √(1 − 4λp²)) / (2λp) (the root near p).
  const Eigen::Vector2d p = c.focal_px / s * Eigen::Vector2d(x, y);
  const double pn = p.norm();
  if (pn < 1e-12 || c.lambda == 0.0) return c.principal + s * p;
  const double disc = 1.0 - 4.0 * c.lambda * pn * pn;
  if (disc < 0.0) return std::nullopt;
  const double r = (1.0 - std::sqrt(disc)) / (2.0 * c.lambda * pn);
  return c.principal + s * (r / pn) * p;
}

}  // namespace

StereoRig StereoRig::euroc(double lambda) {
  StereoRig rig;
  const Eigen::Vector2d centre((rig.width - 1) / 2.0, (rig.height - 1) / 2.0);
  rig.cam1.principal = centre + Eigen::Vector2d(-8.3, 8.9);
  rig.cam2.principal = centre + Eigen::Vector2d(4.5, 15.7);
  rig.cam1.lambda = rig.cam2.lambda = lambda;
  return rig;
}

RigMatches render(const StereoRig& rig) {
  std::mt19937_64 rng(rig.seed);
  std::uniform_real_distribution<double> ux(-1.4, 1.4), uy(-0.9, 0.9), inv_depth(1.0 / 20.0, 1.0 / 1.5);
  std::normal_distribution<double> noise(0.0, rig.noise_px);
  const double s = std::max(rig.width, rig.height) / 2.0;
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= rig.width - 1 && p.y() <= rig.height - 1;
  };
  RigMatches m;
  for (int tries = 0; static_cast<int>(m.x1.size()) < rig.n && tries < 100 * rig.n; ++tries) {
    const double x = ux(rng), y = uy(rng), z = 1.0 / inv_depth(rng);
    const Eigen::Vector3d X1(x * z, y * z, z), X2 = X1 + rig.baseline;
    if (X2.z() < 0.5) continue;
    const auto a = project(rig.cam1, x, y, s), b = project(rig.cam2, X2.x() / X2.z(), X2.y() / X2.z(), s);
    if (!a || !b) continue;
    const Eigen::Vector2d na = *a + Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector2d nb = *b + Eigen::Vector2d(noise(rng), noise(rng));
    if (!inside(na) || !inside(nb)) continue;
    m.x1.push_back(na);
    m.x2.push_back(nb);
  }
  return m;
}

}  // namespace radmatch::testing
