#include "pipeline/calibrate_init.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "camera/division_model.h"
#include "geometry/rotation.h"

namespace radmatch {

namespace {

// Observations farther than this from the start's projection (pixels) stay out of the
// adjustment: a wrong match, or a point the assumed λ0 and f0 put far off.
constexpr double kMaxStartErrorPx = 25.0;
constexpr int kMinCommon = 20;     // correspondences for the first relative pose
constexpr int kMinPnp = 12;        // points for placing a view
constexpr double kMinParallaxDeg = 0.1;  // for a triangulated point (far points still fix rotations)

// The midpoint of the closest approach of two rays (camera centres C, directions d in the
// world); false when they are near parallel or the point lies behind either camera.
bool triangulate_midpoint(const Eigen::Vector3d& c1, const Eigen::Vector3d& d1, const Eigen::Vector3d& c2,
                          const Eigen::Vector3d& d2, Eigen::Vector3d* X) {
  const double cos_angle = d1.normalized().dot(d2.normalized());
  if (cos_angle > std::cos(kMinParallaxDeg * M_PI / 180.0)) return false;
  Eigen::Matrix<double, 3, 2> A;
  A << d1, -d2;
  const Eigen::Vector2d st = (A.transpose() * A).ldlt().solve(A.transpose() * (c2 - c1));
  if (st[0] <= 0 || st[1] <= 0) return false;
  *X = 0.5 * (c1 + st[0] * d1 + c2 + st[1] * d2);
  return X->allFinite();
}

}  // namespace

std::optional<InitialReconstruction> initial_reconstruction(const std::vector<Track>& tracks, int n_views,
                                                            const ImageFrame& frame, double lambda0, double focal0,
                                                            std::string* failure) {
  // The ray (x, y, 1) of each observation, in the camera frame of an undistorted camera of
  // focal f0; NaN where λ0 has no undistortion (such observations take no part).
  std::vector<std::vector<Eigen::Vector3d>> rays(tracks.size());
  for (size_t t = 0; t < tracks.size(); ++t)
    for (const auto& o : tracks[t].observations) {
      const auto u = undistort(frame.normalize(o.x), lambda0);
      rays[t].push_back(u ? Eigen::Vector3d(u->x() / focal0, u->y() / focal0, 1.0)
                          : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
  const auto ray_in = [&](size_t t, int view) -> const Eigen::Vector3d* {
    const auto& obs = tracks[t].observations;
    for (size_t k = 0; k < obs.size(); ++k)
      if (obs[k].view == view) return rays[t][k].allFinite() ? &rays[t][k] : nullptr;
    return nullptr;
  };

  InitialReconstruction rec;
  rec.state.lambda = lambda0;
  rec.state.focal = focal0;
  rec.state.poses.assign(n_views, {});
  rec.state.points.assign(tracks.size(), Eigen::Vector3d::Zero());
  rec.placed.assign(n_views, false);
  rec.triangulated.assign(tracks.size(), false);
  const double px_per_ray = frame.scale * focal0;  // pixels per unit of the ray plane, near the centre

  // The first pair: view 0 and the view among the first ten whose common tracks move most
  // (median displacement), with enough of them.
  int partner = -1;
  double best_motion = 0.0;
  for (int v = 1; v < std::min(n_views, 11); ++v) {
    std::vector<double> motion;
    for (size_t t = 0; t < tracks.size(); ++t) {
      const auto* a = ray_in(t, 0);
      const auto* b = ray_in(t, v);
      if (a && b) motion.push_back((*a - *b).norm());
    }
    if (static_cast<int>(motion.size()) < kMinCommon) break;
    std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
    if (motion[motion.size() / 2] > best_motion) best_motion = motion[motion.size() / 2], partner = v;
  }
  if (partner < 0) {
    *failure = "the first views share too few tracks";
    return std::nullopt;
  }
  std::vector<cv::Point2d> p0, p1;
  std::vector<size_t> pair_tracks;
  for (size_t t = 0; t < tracks.size(); ++t) {
    const auto* a = ray_in(t, 0);
    const auto* b = ray_in(t, partner);
    if (!a || !b) continue;
    p0.emplace_back(a->x(), a->y());
    p1.emplace_back(b->x(), b->y());
    pair_tracks.push_back(t);
  }
  cv::Mat mask, R_cv, t_cv;
  const cv::Mat E = cv::findEssentialMat(p0, p1, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, 0.999, 1.0 / px_per_ray, mask);
  if (E.rows != 3 || E.cols != 3 ||
      cv::recoverPose(E, p0, p1, cv::Mat::eye(3, 3, CV_64F), R_cv, t_cv, mask) < kMinCommon) {
    *failure = "no relative pose between the first views";
    return std::nullopt;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d tr;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(t_cv, tr);
  rec.state.poses[partner] = {angle_axis_of(R), tr.normalized()};
  rec.placed[0] = rec.placed[partner] = true;
  rec.scale_view = partner;

  const auto centre_of = [&](int v) {
    return Eigen::Vector3d(-rotation_of(rec.state.poses[v].rotation).transpose() * rec.state.poses[v].translation);
  };
  const auto direction_of = [&](int v, const Eigen::Vector3d& ray) {
    return Eigen::Vector3d(rotation_of(rec.state.poses[v].rotation).transpose() * ray);
  };
  // Triangulates the tracks not yet triangulated from their first and last placed views.
  const auto triangulate_new = [&]() {
    for (size_t t = 0; t < tracks.size(); ++t) {
      if (rec.triangulated[t]) continue;
      int first = -1, last = -1;
      size_t kf = 0, kl = 0;
      const auto& obs = tracks[t].observations;
      for (size_t k = 0; k < obs.size(); ++k)
        if (rec.placed[obs[k].view]) {
          if (first < 0) first = obs[k].view, kf = k;
          last = obs[k].view, kl = k;
        }
      if (first < 0 || first == last || !rays[t][kf].allFinite() || !rays[t][kl].allFinite()) continue;
      Eigen::Vector3d X;
      if (triangulate_midpoint(centre_of(first), direction_of(first, rays[t][kf]), centre_of(last),
                               direction_of(last, rays[t][kl]), &X)) {
        rec.state.points[t] = X;
        rec.triangulated[t] = true;
      }
    }
  };
  triangulate_new();

  for (int v = 1; v < n_views; ++v) {
    if (rec.placed[v]) continue;
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (size_t t = 0; t < tracks.size(); ++t) {
      if (!rec.triangulated[t]) continue;
      const auto* r = ray_in(t, v);
      if (!r) continue;
      const auto& X = rec.state.points[t];
      object.emplace_back(X.x(), X.y(), X.z());
      image.emplace_back(r->x(), r->y());
    }
    if (static_cast<int>(object.size()) < kMinPnp) continue;
    // The previous placed view's pose as the guess: video views are close.
    int prev = v - 1;
    while (prev > 0 && !rec.placed[prev]) --prev;
    cv::Mat rvec, tvec;
    cv::eigen2cv(rec.state.poses[prev].rotation, rvec);
    cv::eigen2cv(rec.state.poses[prev].translation, tvec);
    std::vector<int> inliers;
    const bool ok = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, true, 200,
                                       static_cast<float>(4.0 / px_per_ray), 0.999, inliers, cv::SOLVEPNP_ITERATIVE);
    if (!ok || static_cast<int>(inliers.size()) < kMinPnp) continue;
    std::vector<cv::Point3d> obj_in;
    std::vector<cv::Point2d> img_in;
    for (int i : inliers) obj_in.push_back(object[i]), img_in.push_back(image[i]);
    cv::solvePnPRefineLM(obj_in, img_in, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec);
    Eigen::Vector3d aa, tv;
    cv::cv2eigen(rvec, aa);
    cv::cv2eigen(tvec, tv);
    if (!aa.allFinite() || !tv.allFinite()) continue;
    rec.state.poses[v] = {aa, tv};
    rec.placed[v] = true;
    triangulate_new();
  }
  const int n_placed = static_cast<int>(std::count(rec.placed.begin(), rec.placed.end(), true));
  if (n_placed < 3) {
    *failure = "fewer than three views could be placed";
    return std::nullopt;
  }

  for (size_t t = 0; t < tracks.size(); ++t) {
    if (!rec.triangulated[t]) continue;
    for (const auto& o : tracks[t].observations) {
      if (!rec.placed[o.view]) continue;
      const auto& pose = rec.state.poses[o.view];
      const Eigen::Vector3d p = rotation_of(pose.rotation) * rec.state.points[t] + pose.translation;
      Eigen::Vector2d x;
      const Eigen::Vector2d x_n = frame.normalize(o.x);
      if (!project_division(p, lambda0, focal0, Eigen::Vector2d::Zero(), &x)) continue;
      if ((x - x_n).norm() * frame.scale > kMaxStartErrorPx) continue;
      rec.observations.push_back({o.view, static_cast<int>(t), x_n});
    }
  }
  return rec;
}

}  // namespace radmatch
