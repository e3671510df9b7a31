#include "data-synth/synth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "data-synth/rng.h"
#include "io/atomic_file.h"

namespace radmatch::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kSceneDepth = 5.0;  // distance of the scene centre from camera 1
constexpr double kNearDepth = kSceneDepth - 1.5, kFarDepth = kSceneDepth + 1.5;  // general and static points

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Focal length in normalised units, for a field of view across the larger image side.
double random_focal_n(Rng& rng) { return 1.0 / std::tan(0.5 * rng.uniform(45.0, 80.0) * kDeg); }

// Camera 2 for general and plane scenes: 0.5–1.5 units from camera 1, mostly sideways,
// looking near the scene centre with a small roll. Returns R, t with X2 = R X1 + t.
void random_second_camera(Rng& rng, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  Eigen::Vector3d dir = rng.unit_vector();
  dir.z() *= 0.3;
  const Eigen::Vector3d C2 = rng.uniform(0.5, 1.5) * dir.normalized();
  const Eigen::Vector3d target(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), kSceneDepth);
  const Eigen::Vector3d z = (target - C2).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d look;
  look.row(0) = x;
  look.row(1) = y;
  look.row(2) = z;
  R = Eigen::AngleAxisd(rng.uniform(-10.0, 10.0) * kDeg, Eigen::Vector3d::UnitZ()) * look;
  t = -R * C2;
}

Eigen::Matrix3d unit_frobenius(const Eigen::Matrix3d& M) { return M / M.norm(); }

// SceneTruth::max_motion_px for the motion (R, t): the largest |x2 − x2⁰| over a 64×48 grid of
// image 1 (its borders included) at the nearest and the farthest scene depth.
double max_image_motion(const SceneTruth& truth, const Eigen::Matrix3d& K1inv, const Eigen::Matrix3d& K2,
                        const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  const SceneParams& p = truth.params;
  constexpr int kCols = 64, kRows = 48;
  double worst = -1.0;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) {
      const Eigen::Vector2d x1((p.width1 - 1.0) * c / (kCols - 1), (p.height1 - 1.0) * r / (kRows - 1));
      const auto p1 = undistort(truth.cam1.normalize(x1), p.lambda1);
      if (!p1) continue;
      const Eigen::Vector3d ray = K1inv * Eigen::Vector3d(p1->x(), p1->y(), 1.0);
      const Eigen::Vector3d q0 = K2 * ray;
      const auto x0n = distort(q0.head<2>() / q0.z(), p.lambda2);
      if (!x0n) continue;
      const Eigen::Vector2d x0 = truth.cam2.denormalize(*x0n);
      for (double depth : {kNearDepth, kFarDepth}) {
        const Eigen::Vector3d q2 = K2 * (R * (depth * ray) + t);
        if (q2.z() <= 0.0) continue;
        const auto x2n = distort(q2.head<2>() / q2.z(), p.lambda2);
        if (!x2n) continue;
        worst = std::max(worst, (truth.cam2.denormalize(*x2n) - x0).norm());
      }
    }
  if (!(worst > 0.0)) throw std::runtime_error("synth: cannot measure the motion of the static scene");
  return worst;
}

// Camera 2 of a static scene: a random rotation axis and translation direction (the
// translation worth 30–100 % of a rotation of the same image motion at the scene centre),
// scaled so that max_image_motion is a target drawn in [0.1, 0.9] px. The motion is nearly
// linear in the scale, so a few rescalings by target / measured converge.
void static_second_camera(Rng& rng, SceneTruth& truth, const Eigen::Matrix3d& K1inv, const Eigen::Matrix3d& K2) {
  const Eigen::Vector3d axis = rng.unit_vector();
  const double angle0 = rng.uniform(0.0, 1.0);
  const Eigen::Vector3d t0 = rng.uniform(0.3, 1.0) * kSceneDepth * rng.unit_vector();
  const double target = rng.uniform(0.1, 0.9);
  double k = 1e-4, motion = 0.0;
  for (int it = 0; it < 30; ++it) {
    truth.R = Eigen::AngleAxisd(k * angle0, axis).toRotationMatrix();
    truth.t = k * t0;
    motion = max_image_motion(truth, K1inv, K2, truth.R, truth.t);
    if (std::abs(motion / target - 1.0) < 1e-9) break;
    k *= target / motion;
  }
  truth.max_motion_px = motion;
}

}  // namespace

std::optional<SceneType> parse_scene(std::string_view name) {
  if (name == "general") return SceneType::General;
  if (name == "plane") return SceneType::Plane;
  if (name == "rotation") return SceneType::Rotation;
  if (name == "static") return SceneType::Static;
  if (name == "plane_parallax") return SceneType::PlaneParallax;
  return std::nullopt;
}

const char* scene_name(SceneType scene) {
  switch (scene) {
    case SceneType::General: return "general";
    case SceneType::Plane: return "plane";
    case SceneType::Rotation: return "rotation";
    case SceneType::Static: return "static";
    case SceneType::PlaneParallax: return "plane_parallax";
  }
  return "?";
}

const std::vector<std::string>& scene_names() {
  static const std::vector<std::string> names = {
      scene_name(SceneType::General), scene_name(SceneType::Plane), scene_name(SceneType::Rotation),
      scene_name(SceneType::Static), scene_name(SceneType::PlaneParallax)};
  return names;
}

Scene generate(const SceneParams& p) {
  if (p.width1 < 2 || p.height1 < 2 || p.width2 < 2 || p.height2 < 2)
    throw std::invalid_argument("image sizes must be at least 2x2");
  if (p.n < 0) throw std::invalid_argument("the number of correspondences must be non-negative");
  if (!(p.outlier_fraction >= 0.0 && p.outlier_fraction <= 1.0))
    throw std::invalid_argument("the outlier fraction must be in [0, 1]");
  if (!(p.noise_px >= 0.0) || !std::isfinite(p.noise_px))
    throw std::invalid_argument("the noise must be a finite non-negative number of pixels");
  if (!std::isfinite(p.lambda1) || !std::isfinite(p.lambda2))
    throw std::invalid_argument("lambda must be finite");
  if (!(p.zoom >= 0.0) || !std::isfinite(p.zoom)) throw std::invalid_argument("the zoom must be finite and >= 0");
  if (p.scene == SceneType::PlaneParallax && !(p.plane_fraction >= 0.0 && p.plane_fraction <= 1.0))
    throw std::invalid_argument("the plane fraction must be in [0, 1]");

  Rng rng(p.seed);
  Scene scene;
  SceneTruth& truth = scene.truth;
  truth.params = p;
  truth.cam1 = DivisionCamera::for_image(p.width1, p.height1, p.lambda1);
  truth.cam2 = DivisionCamera::for_image(p.width2, p.height2, p.lambda2);
  const double f1 = random_focal_n(rng);
  double f2 = random_focal_n(rng);
  if (p.scene == SceneType::Static) f2 = f1;  // the same camera, barely moved
  if (p.zoom > 0.0) f2 = p.zoom * f1;
  truth.focal1_px = f1 * truth.cam1.scale;
  truth.focal2_px = f2 * truth.cam2.scale;
  const Eigen::Matrix3d K1 = Eigen::Vector3d(f1, f1, 1.0).asDiagonal();
  const Eigen::Matrix3d K2 = Eigen::Vector3d(f2, f2, 1.0).asDiagonal();
  const Eigen::Matrix3d K1inv = K1.inverse();

  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double plane_d = 0.0;
  if (p.scene == SceneType::Rotation) {
    truth.R = Eigen::AngleAxisd(rng.uniform(5.0, 20.0) * kDeg, rng.unit_vector()).toRotationMatrix();
    truth.t.setZero();
    truth.H = unit_frobenius(K2 * truth.R * K1inv);
  } else if (p.scene == SceneType::Static) {
    static_second_camera(rng, truth, K1inv, K2);
    truth.F = unit_frobenius(K2.inverse().transpose() * skew(truth.t) * truth.R * K1inv);
  } else {
    random_second_camera(rng, truth.R, truth.t);
    truth.F = unit_frobenius(K2.inverse().transpose() * skew(truth.t) * truth.R * K1inv);
    if (p.scene == SceneType::Plane || p.scene == SceneType::PlaneParallax) {
      // A plane through the scene centre, tilted up to 50° from facing camera 1, with both
      // cameras on the same side of it.
      for (int attempt = 0;; ++attempt) {
        Eigen::Vector3d axis(rng.normal(), rng.normal(), 0.0);
        if (axis.norm() < 1e-6) continue;
        normal = Eigen::AngleAxisd(rng.uniform(0.0, 50.0) * kDeg, axis.normalized()) *
                 Eigen::Vector3d(0, 0, -1);
        plane_d = normal.dot(Eigen::Vector3d(0, 0, kSceneDepth));
        const Eigen::Vector3d C2 = -truth.R.transpose() * truth.t;
        if ((normal.dot(C2) - plane_d) * (0.0 - plane_d) > 0.0) break;
        if (attempt > 100) throw std::runtime_error("synth: cannot place the plane");
      }
      truth.plane = Eigen::Vector4d(normal.x(), normal.y(), normal.z(), plane_d);
      truth.H = unit_frobenius(K2 * (truth.R + truth.t * normal.transpose() / plane_d) * K1inv);
    }
  }

  const int n_out = static_cast<int>(std::lround(p.outlier_fraction * p.n));
  const int n_in = p.n - n_out;
  // plane_parallax: the first n_plane inliers on the plane, the rest off it.
  const int n_plane =
      p.scene == SceneType::PlaneParallax ? static_cast<int>(std::lround(p.plane_fraction * n_in)) : n_in;
  scene.matches.reserve(p.n);
  const long max_attempts = 1000L * (n_in + 10);
  long attempts = 0;
  while (static_cast<int>(scene.matches.size()) < n_in) {
    if (++attempts > max_attempts)
      throw std::runtime_error("synth: the two views overlap too little to place the points");
    const Eigen::Vector2d x1(rng.uniform(0.0, p.width1 - 1.0), rng.uniform(0.0, p.height1 - 1.0));
    const auto p1 = undistort(truth.cam1.normalize(x1), p.lambda1);
    if (!p1) continue;
    const Eigen::Vector3d ray = K1inv * Eigen::Vector3d(p1->x(), p1->y(), 1.0);
    double depth = 1.0;
    if (p.scene == SceneType::General || p.scene == SceneType::Static) {
      depth = rng.uniform(kNearDepth, kFarDepth);
    } else if (p.scene == SceneType::Plane) {
      const double denom = normal.dot(ray);
      if (std::abs(denom) < 1e-9) continue;
      depth = plane_d / denom;
      if (depth <= 0.1) continue;
    } else if (p.scene == SceneType::PlaneParallax) {
      const double denom = normal.dot(ray);
      if (std::abs(denom) < 1e-9) continue;
      const double plane_depth = plane_d / denom;
      if (static_cast<int>(scene.matches.size()) < n_plane) {
        depth = plane_depth;
        if (depth <= 0.1) continue;
      } else {
        depth = rng.uniform(kNearDepth, kFarDepth);
        if (std::abs(depth - plane_depth) < 0.75) continue;
      }
    }
    const Eigen::Vector3d X2 = truth.R * (depth * ray) + truth.t;
    if (X2.z() <= 0.1 * depth) continue;
    const Eigen::Vector3d q2 = K2 * X2;
    const auto x2n = distort(q2.head<2>() / q2.z(), p.lambda2);
    if (!x2n) continue;
    const Eigen::Vector2d x2 = truth.cam2.denormalize(*x2n);
    if (x2.x() < 0.0 || x2.y() < 0.0 || x2.x() > p.width2 - 1.0 || x2.y() > p.height2 - 1.0) continue;
    Correspondence c{x1, x2, true};
    if (p.noise_px > 0.0) {
      c.x1 += p.noise_px * Eigen::Vector2d(rng.normal(), rng.normal());
      c.x2 += p.noise_px * Eigen::Vector2d(rng.normal(), rng.normal());
      // A detector reports points inside the frame.
      c.x1 = c.x1.cwiseMax(0.0).cwiseMin(Eigen::Vector2d(p.width1 - 1.0, p.height1 - 1.0));
      c.x2 = c.x2.cwiseMax(0.0).cwiseMin(Eigen::Vector2d(p.width2 - 1.0, p.height2 - 1.0));
    }
    scene.matches.push_back(c);
  }
  for (int i = 0; i < n_out; ++i) {
    Correspondence c;
    c.x1 = Eigen::Vector2d(rng.uniform(0.0, p.width1 - 1.0), rng.uniform(0.0, p.height1 - 1.0));
    c.x2 = Eigen::Vector2d(rng.uniform(0.0, p.width2 - 1.0), rng.uniform(0.0, p.height2 - 1.0));
    c.inlier = false;
    scene.matches.push_back(c);
  }
  // Interleave outliers with inliers (Fisher–Yates on our own generator).
  if (p.scene != SceneType::PlaneParallax) {
    for (size_t i = scene.matches.size(); i > 1; --i) std::swap(scene.matches[i - 1], scene.matches[rng.index(i)]);
    return scene;
  }
  // The same shuffle, with the inliers' plane membership carried along.
  std::vector<int> tag(scene.matches.size());
  for (size_t i = 0; i < tag.size(); ++i) tag[i] = static_cast<int>(i);
  for (size_t i = scene.matches.size(); i > 1; --i) {
    const size_t j = rng.index(i);
    std::swap(scene.matches[i - 1], scene.matches[j]);
    std::swap(tag[i - 1], tag[j]);
  }
  for (size_t i = 0; i < tag.size(); ++i)
    if (tag[i] >= n_plane && tag[i] < n_in) truth.off_plane.push_back(static_cast<int>(i));
  return scene;
}

namespace {
nlohmann::json matrix_json(const Eigen::Matrix3d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return rows;
}
nlohmann::json camera_json(const DivisionCamera& cam, double focal_px) {
  return {{"width", cam.width},     {"height", cam.height},       {"center", {cam.center.x(), cam.center.y()}},
          {"scale", cam.scale},     {"lambda", cam.lambda},       {"lambda_px", cam.lambda_px()},
          {"focal_px", focal_px}};
}
}  // namespace

nlohmann::json truth_to_json(const SceneTruth& t) {
  const SceneParams& p = t.params;
  nlohmann::json j;
  j["scene"] = scene_name(p.scene);
  j["images"] = {camera_json(t.cam1, t.focal1_px), camera_json(t.cam2, t.focal2_px)};
  j["lambda"] = {p.lambda1, p.lambda2};
  j["F"] = t.F ? matrix_json(*t.F) : nlohmann::json(nullptr);
  j["H"] = t.H ? matrix_json(*t.H) : nlohmann::json(nullptr);
  j["R"] = matrix_json(t.R);
  j["t"] = {t.t.x(), t.t.y(), t.t.z()};
  if (t.plane) j["plane"] = {{"normal", {(*t.plane)[0], (*t.plane)[1], (*t.plane)[2]}}, {"d", (*t.plane)[3]}};
  if (t.max_motion_px) j["max_motion_px"] = *t.max_motion_px;
  if (p.scene == SceneType::PlaneParallax) {
    j["plane_fraction"] = p.plane_fraction;
    j["off_plane"] = t.off_plane;
  }
  if (p.zoom > 0.0) j["zoom"] = p.zoom;
  j["noise_px"] = p.noise_px;
  j["outlier_fraction"] = p.outlier_fraction;
  j["n"] = p.n;
  j["seed"] = p.seed;
  j["convention"] =
      "x_n = (x - center)/scale; p = (x_n, 1 + lambda*|x_n|^2); p2^T F p1 = 0; p2 ~ H p1; "
      "matrices unit Frobenius norm; X2 = R X1 + t";
  return j;
}

void write_matches(std::ostream& out, const Scene& scene) {
  const SceneParams& p = scene.truth.params;
  out << "# radmatch synth: scene " << scene_name(p.scene) << ", seed " << p.seed << "\n"
      << "# x1 y1 x2 y2 inlier  (pixels of the distorted images, OpenCV convention)\n";
  out << std::setprecision(17);
  for (const auto& c : scene.matches)
    out << c.x1.x() << ' ' << c.x1.y() << ' ' << c.x2.x() << ' ' << c.x2.y() << ' ' << (c.inlier ? 1 : 0) << '\n';
}

void write_scene(const std::string& dir, const Scene& scene) {
  std::ostringstream matches;
  write_matches(matches, scene);
  write_file_atomically(dir + "/matches.txt", matches.str());
  write_file_atomically(dir + "/truth.json", truth_to_json(scene.truth).dump(2) + "\n");
}

}  // namespace radmatch::synth
