// Correspondences of a calibrated stereo rig (issue 37): two cameras, each with its own
// principal point, seeing random points at 1.5–20 m, through either the division model about
// the principal point or OpenCV's radial model (x_d = x (1 + k1 r² + k2 r⁴)). The EuRoC MAV
// rig by default: 752 × 480, f 458 px, principal points (−8.3, +8.9) and (+4.5, +15.7) px from
// the image centre, cameras 0.11 m apart sideways.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace radmatch::testing {

struct RigCamera {
  double focal_px = 458.0;
  Eigen::Vector2d principal = Eigen::Vector2d::Zero();  // pixels
  // Division model in radmatch's units (s = max(W, H)/2, about the principal point), or,
  // with radtan, OpenCV's k1, k2 on the pinhole coordinates.
  double lambda = -0.22;
  bool radtan = false;
  double k1 = -0.2834, k2 = 0.0740;
};

struct StereoRig {
  int width = 752, height = 480;
  RigCamera cam1, cam2;
  Eigen::Vector3d baseline = Eigen::Vector3d(-0.11, 0.0, 0.0);  // X2 = X1 + baseline (no rotation)
  double noise_px = 0.3;
  int n = 300;
  uint64_t seed = 1;

  // The EuRoC rig's two cameras (division model at λ, the default baseline).
  static StereoRig euroc(double lambda = -0.22);
};

struct RigMatches {
  std::vector<Eigen::Vector2d> x1, x2;  // pixels of the distorted images
};

RigMatches render(const StereoRig& rig);

}  // namespace radmatch::testing
