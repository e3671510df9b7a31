// The focal length of a camera from its views of a planar board: Zhang's closed form ("A flexible
// new technique for camera calibration", 2000, §3.1) for square pixels and the principal point at
// the distortion centre, on the board-to-view homographies of the pooled estimate (pixels
// undistorted by its λ, pooled_lambda.h).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace radmatch {

struct BoardFocal {
  double focal = 0.0;            // normalised units (pixels / s)
  std::optional<double> sigma;   // the jackknife over the views (three or more)
};

// Each H = K [r1 r2 t] (K = diag(f, f, 1), any scale) gives two equations linear in w = 1/f²,
// from ω = K⁻ᵀK⁻¹ = diag(w, w, 1): h1ᵀωh2 = 0 and h1ᵀωh1 = h2ᵀωh2 (h_i H's columns), solved by
// least squares over the views (each H scaled to unit norm). None with fewer than two views or
// when w ≤ 0 (boards square to the camera leave f free: their equations vanish).
std::optional<BoardFocal> board_focal(const std::vector<Eigen::Matrix3d>& homographies);

}  // namespace radmatch
