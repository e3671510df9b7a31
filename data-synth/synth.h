// Synthetic two-view scenes with ground truth, for tests, benchmarks and `radmatch synth`.
//
// Points are sampled uniformly in the distorted image 1 (so they cover the frame whatever λ1),
// lifted to 3D by the scene (depth in a box, a plane, or any depth for a pure rotation; a
// static scene is the general box seen by the same camera after a sub-pixel motion),
// projected by a pinhole camera into image 2 and distorted with λ2; points leaving image 2
// or outside the division model's domain are drawn again. Noise is added to the distorted
// pixels; outliers are uniform in each image. Same parameters and seed, same output.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "camera/division_model.h"

namespace radmatch::synth {

// static: general depths, camera 2 has camera 1's focal length and moved by a tiny random
// rotation and translation (t ≠ 0), scaled so that the largest image motion of a scene point
// (SceneTruth::max_motion_px) is uniform in [0.1, 0.9] px.
// plane_parallax: a dominant plane (the plane scene's) with a minority of points off it: of the
// inliers, round(plane_fraction · inliers) on the plane, the others at the general depths
// (3.5–6.5) at least 0.75 units in depth from the plane along their ray (SceneTruth::off_plane).
enum class SceneType { General, Plane, Rotation, Static, PlaneParallax };
std::optional<SceneType> parse_scene(std::string_view name);
const char* scene_name(SceneType scene);
// Every scene's name, in the order of SceneType.
const std::vector<std::string>& scene_names();

struct SceneParams {
  SceneType scene = SceneType::General;
  int width1 = 1000, height1 = 1000;
  int width2 = 1000, height2 = 1000;
  double lambda1 = 0.0, lambda2 = 0.0;  // normalised units
  double noise_px = 0.0;                // σ of Gaussian noise on each pixel coordinate
  double outlier_fraction = 0.0;        // in [0, 1]
  int n = 200;                          // correspondences in all
  uint64_t seed = 1;
  double plane_fraction = 0.85;         // plane_parallax: the share of the inliers on the plane
  // > 0: camera 2's focal length is this many times camera 1's (a zoom; rotation and plane
  // scenes), instead of drawn on its own.
  double zoom = 0.0;
};

struct Correspondence {
  Eigen::Vector2d x1, x2;  // pixels of the distorted images
  bool inlier = true;
};

struct SceneTruth {
  SceneParams params;
  DivisionCamera cam1, cam2;
  double focal1_px = 0.0, focal2_px = 0.0;  // pinhole focal lengths, undistorted pixels
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // X2 = R X1 + t (camera frames)
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  // In the convention of docs/conventions.md, unit Frobenius norm. F does not exist for a pure
  // rotation (t = 0); H exists for plane and rotation scenes.
  std::optional<Eigen::Matrix3d> F;
  std::optional<Eigen::Matrix3d> H;
  std::optional<Eigen::Vector4d> plane;  // n·X1 = d in camera 1 as (n, d), |n| = 1
  // Static scenes: the largest image motion of a point of the scene, pixels of image 2:
  // |x2 − x2⁰|, x2⁰ where camera 2 would see the point had it not moved (x2⁰ = x1 for equal
  // image sizes and λ's), over image 1 at the scene's nearest and farthest depth (3.5 and 6.5;
  // the generated and the rendered points lie between). Measured on a 64×48 grid of image 1;
  // under so small a motion a pixel moves by a + b/depth to first order, so its largest motion
  // over the depths is at one end. A bound for every noise-free correspondence.
  std::optional<double> max_motion_px;
  // plane_parallax: the indices of the matches that are inliers off the plane (ascending).
  std::vector<int> off_plane;
};

struct Scene {
  SceneTruth truth;
  std::vector<Correspondence> matches;
};

// Throws std::invalid_argument on parameters that cannot make a scene.
Scene generate(const SceneParams& params);

nlohmann::json truth_to_json(const SceneTruth& truth);
void write_matches(std::ostream& out, const Scene& scene);
// Writes DIR/matches.txt and DIR/truth.json (each through a temporary name, then renamed).
// Throws std::runtime_error naming the file on I/O failure.
void write_scene(const std::string& dir, const Scene& scene);

}  // namespace radmatch::synth
