// Synthetic two-view scenes with ground truth, for tests, benchmarks and `radmatch synth`.
//
// Points are sampled uniformly in the distorted image 1 (so they cover the frame whatever λ1),
// lifted to 3D by the scene (depth in a box, a plane, or any depth for a pure rotation),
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

enum class SceneType { General, Plane, Rotation };
std::optional<SceneType> parse_scene(std::string_view name);
const char* scene_name(SceneType scene);

struct SceneParams {
  SceneType scene = SceneType::General;
  int width1 = 1000, height1 = 1000;
  int width2 = 1000, height2 = 1000;
  double lambda1 = 0.0, lambda2 = 0.0;  // normalised units
  double noise_px = 0.0;                // σ of Gaussian noise on each pixel coordinate
  double outlier_fraction = 0.0;        // in [0, 1]
  int n = 200;                          // correspondences in all
  uint64_t seed = 1;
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
