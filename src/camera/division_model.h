// The one-parameter division model of Fitzgibbon 2001 (§3), in radmatch's conventions:
//   distortion centre c = ((W-1)/2, (H-1)/2) unless given, scale s = max(W,H)/2,
//   normalised distorted point x_n = (x - c)/s, undistorted p_n = x_n / (1 + λ|x_n|²).
// λ is in normalised units (negative = barrel); λ_px = λ/s² is the same model in pixels.
//
// Domain. undistort is defined where 1 + λr² > 0 and, for λ > 0, r ≤ 1/√λ (beyond that
// radius the map folds back and has no inverse). distort takes the root of
// λ·r_p·r² − r + r_p = 0 continuous with r = r_p at λ = 0; it exists for λ ≤ 0 always and
// for λ > 0 while r_p ≤ 1/(2√λ). Outside the domain the functions return std::nullopt.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>

#include "geometry/image_frame.h"

namespace radmatch {

// Normalised point maps (single points).
std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& x_n, double lambda);
std::optional<Eigen::Vector2d> distort(const Eigen::Vector2d& p_n, double lambda);

// Jacobians d(out)/d(in) of the two maps, on the same domains.
std::optional<Eigen::Matrix2d> undistort_jacobian(const Eigen::Vector2d& x_n, double lambda);
std::optional<Eigen::Matrix2d> distort_jacobian(const Eigen::Vector2d& p_n, double lambda);

// The homogeneous undistorted point (x, y, 1 + λ|x|²) ~ (p_n, 1) that F and H act on.
inline Eigen::Vector3d lift(const Eigen::Vector2d& x_n, double lambda) {
  return {x_n.x(), x_n.y(), 1.0 + lambda * x_n.squaredNorm()};
}

// Array forms: out[i] is written where the point is in the domain; valid[i] says whether it
// was (out[i] is left unchanged otherwise). Returns the number of valid points.
int undistort(std::span<const Eigen::Vector2d> x_n, double lambda, std::span<Eigen::Vector2d> out,
              std::span<bool> valid);
int distort(std::span<const Eigen::Vector2d> p_n, double lambda, std::span<Eigen::Vector2d> out,
            std::span<bool> valid);

// One image's distortion: its frame (centre and scale, geometry/image_frame.h) and λ in
// normalised units.
struct DivisionCamera : ImageFrame {
  double lambda = 0.0;

  static DivisionCamera for_image(int width, int height, double lambda = 0.0,
                                  std::optional<Eigen::Vector2d> center = std::nullopt);

  double lambda_px() const { return ImageFrame::lambda_px(lambda); }

  // Pixel maps: distorted pixel -> undistorted pixel (same c and s) and back.
  std::optional<Eigen::Vector2d> undistort_px(const Eigen::Vector2d& px) const;
  std::optional<Eigen::Vector2d> distort_px(const Eigen::Vector2d& px) const;
};

}  // namespace radmatch
