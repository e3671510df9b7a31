// One image's normalised frame, the convention every part of radmatch shares
// (docs/conventions.md): distortion centre c = ((W-1)/2, (H-1)/2) unless given, scale
// s = max(W,H)/2, normalised point x_n = (x - c)/s, pixels as OpenCV's ((0,0) the centre of
// the top-left pixel).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <optional>

namespace radmatch {

struct ImageFrame {
  int width = 0;
  int height = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double scale = 1.0;

  static Eigen::Vector2d default_center(int width, int height) {
    return {(width - 1) / 2.0, (height - 1) / 2.0};
  }
  static double default_scale(int width, int height) { return std::max(width, height) / 2.0; }
  static ImageFrame for_image(int width, int height, std::optional<Eigen::Vector2d> center = std::nullopt) {
    ImageFrame f;
    f.width = width;
    f.height = height;
    f.center = center.value_or(default_center(width, height));
    f.scale = default_scale(width, height);
    return f;
  }

  Eigen::Vector2d normalize(const Eigen::Vector2d& px) const { return (px - center) / scale; }
  Eigen::Vector2d denormalize(const Eigen::Vector2d& n) const { return center + scale * n; }
  // λ in pixel units (λ/s²) of a λ in normalised units.
  double lambda_px(double lambda) const { return lambda / (scale * scale); }
  bool same_size(const ImageFrame& o) const { return width == o.width && height == o.height; }
};

}  // namespace radmatch
