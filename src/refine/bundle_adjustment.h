// Bundle adjustment of one camera's intrinsics over many views of a static scene (calibrate.h):
// one shared division-model λ (Fitzgibbon 2001, §2), one focal length, optionally the distortion
// centre, a pose per view and a 3D point per track, minimising the reprojection error in pixels
// of the original, distorted images under a Huber loss (Ceres, sparse Schur).
//
// The projection of point X into view v: p = R_v X + t_v, the undistorted normalised point
// u = f · (p_x, p_y) / p_z, distorted by the closed-form inverse of the division model,
// x = 2u / (1 + √(1 − 4λ|u|²)) (the root of λ|u| r² − r + |u| = 0 that tends to |u| as λ → 0),
// plus the centre's offset δ; the observation is x_n = (x_px − c)/s with the assumed centre c.
//
// The gauge (a similarity of the whole scene) is fixed by holding one view's pose and the length
// of another view's translation (on the sphere). σ's come from Ceres's Covariance (sparse QR) of
// the robustified Jacobian, scaled by the residual variance; a rank-deficient problem (a camera
// that never left a degenerate motion) has none.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace radmatch {

struct BundleObservation {
  int view = 0, point = 0;
  Eigen::Vector2d x_n = Eigen::Vector2d::Zero();  // normalised with the assumed centre
};

struct BundlePose {
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();     // angle-axis of R (world → camera)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // t: p = R X + t
};

struct BundleState {
  double lambda = 0.0;
  double focal = 1.0;                               // normalised units: f_px / s
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // the centre's offset δ, normalised units
  std::vector<BundlePose> poses;
  std::vector<Eigen::Vector3d> points;
};

struct BundleOptions {
  double scale_px = 1.0;        // s: pixels per normalised unit (the residuals are in pixels)
  double loss_px = 1.0;         // Huber scale
  int max_iterations = 60;
  bool fit_centre = false;
  bool fit_focal = true;   // false: the focal length is held at its start
  bool fit_lambda = true;  // false: λ is held at its start
  // With the centre held: its uncertainty (σ, normalised units, each axis) as a nuisance of λ's
  // σ; 0: the centre is exact.
  double centre_sigma = 0.0;
  double lambda_min = -2.0, lambda_max = 1.0;
  double focal_min = 0.05, focal_max = 20.0;
  // A camera that only turns (the H case): every translation held at zero, every point a
  // direction (unit length, on the sphere); the gauge is the fixed view's rotation.
  bool rotation_only = false;
  int fixed_view = 0;   // its pose is held
  int scale_view = 1;   // the length of its translation is held
  bool covariance = true;
  int threads = 1;
};

struct BundleResult {
  BundleState state;
  bool usable = false;  // the solver ran to a finite result
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double residual_sigma_px = 0.0;  // √(Σ r² / (n − p)) over all residual components
  // Standard deviations (normalised units), when the covariance is of full rank.
  std::optional<double> lambda_sigma, focal_sigma;
  std::optional<Eigen::Vector2d> centre_sigma;
  // λ's σ without the centre's part (the fit's own), when the centre is a nuisance.
  std::optional<double> lambda_sigma_fit;
  std::string covariance_failure;  // why there are no σ's
  std::vector<double> residual_px;  // |r| per observation
};

BundleResult bundle_adjust(const std::vector<BundleObservation>& observations, const BundleState& start,
                           const BundleOptions& options);

// The model's projection (above) of a camera-frame point, normalised units; false behind the
// camera or outside the division model's image circle.
bool project_division(const Eigen::Vector3d& p_camera, double lambda, double focal, const Eigen::Vector2d& centre,
                      Eigen::Vector2d* x_n);

}  // namespace radmatch
