#include "pipeline/calibrate_init.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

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
constexpr int kMinViewObservations = 8;
// The incremental adjustments hold λ0 and f0 until this many views are placed (on the GoPro
// frames, 0 and 12 left three of nine starts near the optimum, 20 six of nine).
constexpr int kHoldIntrinsicsViews = 20;
// Points whose rays from the views that see them meet at less than this angle (degrees) stay
// out of the adjustments: a point near the direction of motion has a depth no view fixes, and
// its null direction would make the joint covariance rank-deficient.
constexpr double kMinAdjustedParallaxDeg = 0.5;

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

// The ray (x, y, 1) of each observation of each track for a camera of focal f undistorted with
// λ (unit length for directions); NaN where λ has no undistortion (those take no part).
class TrackRays {
 public:
  TrackRays(const std::vector<Track>& tracks, const ImageFrame& frame, bool unit)
      : tracks_(tracks), frame_(frame), unit_(unit), rays_(tracks.size()) {}
  void compute(double lambda, double focal) {
    for (size_t t = 0; t < tracks_.size(); ++t) {
      rays_[t].clear();
      for (const auto& o : tracks_[t].observations) {
        const auto u = undistort(frame_.normalize(o.x), lambda);
        Eigen::Vector3d r = u ? Eigen::Vector3d(u->x() / focal, u->y() / focal, 1.0)
                              : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
        rays_[t].push_back(unit_ ? Eigen::Vector3d(r.normalized()) : r);
      }
    }
  }
  // Observation k of track t.
  const Eigen::Vector3d& at(size_t t, size_t k) const { return rays_[t][k]; }
  // Track t's ray in `view`, or null (not seen there, or no undistortion).
  const Eigen::Vector3d* in(size_t t, int view) const {
    const auto& obs = tracks_[t].observations;
    for (size_t k = 0; k < obs.size(); ++k)
      if (obs[k].view == view) return rays_[t][k].allFinite() ? &rays_[t][k] : nullptr;
    return nullptr;
  }

 private:
  const std::vector<Track>& tracks_;
  const ImageFrame& frame_;
  bool unit_;
  std::vector<std::vector<Eigen::Vector3d>> rays_;
};

// Nothing placed or triangulated yet.
InitialReconstruction empty_reconstruction(int n_views, size_t n_tracks, double lambda, double focal) {
  InitialReconstruction rec;
  rec.state.lambda = lambda;
  rec.state.focal = focal;
  rec.state.poses.assign(n_views, {});
  rec.state.points.assign(n_tracks, Eigen::Vector3d::Zero());
  rec.placed.assign(n_views, false);
  rec.triangulated.assign(n_tracks, false);
  return rec;
}

}  // namespace

// The observations of points seen at least twice, in views with at least kMinViewObservations
// of them (repeated until stable): a point seen once, or a view held by a handful of points,
// leaves the joint covariance rank-deficient.
std::vector<BundleObservation> well_constrained(std::vector<BundleObservation> obs, size_t n_points, size_t n_views) {
  for (bool changed = true; changed;) {
    std::vector<int> per_point(n_points, 0), per_view(n_views, 0);
    for (const auto& o : obs) ++per_point[o.point], ++per_view[o.view];
    const size_t before = obs.size();
    std::erase_if(obs, [&](const BundleObservation& o) {
      return per_point[o.point] < 2 || per_view[o.view] < kMinViewObservations;
    });
    changed = obs.size() != before;
  }
  return obs;
}


// The largest angle (degrees) between the rays to X from the state's views that see track t.
static double parallax_deg(const Track& track, const InitialReconstruction& rec, const BundleState& state,
                    const Eigen::Vector3d& X) {
  std::vector<Eigen::Vector3d> dirs;
  for (const auto& o : track.observations) {
    if (!rec.placed[o.view]) continue;
    const auto& pose = state.poses[o.view];
    dirs.push_back((X + rotation_of(pose.rotation).transpose() * pose.translation).normalized());
  }
  double best = 0.0;
  for (size_t i = 0; i < dirs.size(); ++i)
    for (size_t j = i + 1; j < dirs.size(); ++j) best = std::max(best, std::acos(std::clamp(dirs[i].dot(dirs[j]), -1.0, 1.0)));
  return best * 180.0 / M_PI;
}

// Every observation of a triangulated track in a placed view that the state reprojects within
// max_px, of points whose rays meet at kMinAdjustedParallaxDeg or more (well_constrained).
std::vector<BundleObservation> observations_within(const std::vector<Track>& tracks, const InitialReconstruction& rec,
                                                   const BundleState& state, const ImageFrame& frame, double max_px) {
  std::vector<BundleObservation> out;
  for (size_t t = 0; t < tracks.size(); ++t) {
    if (!rec.triangulated[t]) continue;
    if (!rec.rotation_only && parallax_deg(tracks[t], rec, state, state.points[t]) < kMinAdjustedParallaxDeg) continue;
    for (const auto& o : tracks[t].observations) {
      if (!rec.placed[o.view]) continue;
      const auto& pose = state.poses[o.view];
      const Eigen::Vector3d p = rotation_of(pose.rotation) * state.points[t] + pose.translation;
      Eigen::Vector2d x;
      const Eigen::Vector2d x_n = frame.normalize(o.x);
      if (!project_division(p, state.lambda, state.focal, state.centre, &x)) continue;
      if ((x - x_n).norm() * frame.scale <= max_px) out.push_back({o.view, static_cast<int>(t), x_n});
    }
  }
  return well_constrained(std::move(out), state.points.size(), state.poses.size());
}

std::optional<InitialReconstruction> initial_reconstruction(const std::vector<Track>& tracks, int n_views,
                                                            const ImageFrame& frame, double lambda0, double focal0,
                                                            const BundleOptions& adjust, std::string* failure) {
  TrackRays rays(tracks, frame, /*unit=*/false);
  rays.compute(lambda0, focal0);
  const auto ray_in = [&](size_t t, int view) { return rays.in(t, view); };
  InitialReconstruction rec = empty_reconstruction(n_views, tracks.size(), lambda0, focal0);
  double px_per_ray = frame.scale * focal0;  // pixels per unit of the ray plane, near the centre

  // The first pair: the first view r that shares enough tracks with a view among the ten after
  // it, and of those the one whose common tracks move most (median displacement).
  int reference = -1, partner = -1;
  for (int r = 0; r + 1 < n_views && partner < 0; ++r) {
    double best_motion = 0.0;
    for (int v = r + 1; v < std::min(n_views, r + 11); ++v) {
      std::vector<double> motion;
      for (size_t t = 0; t < tracks.size(); ++t) {
        const auto* a = ray_in(t, r);
        const auto* b = ray_in(t, v);
        if (a && b) motion.push_back((*a - *b).norm());
      }
      if (static_cast<int>(motion.size()) < kMinCommon) break;
      std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
      if (motion[motion.size() / 2] > best_motion) best_motion = motion[motion.size() / 2], partner = v;
    }
    if (partner >= 0) reference = r;
  }
  if (partner < 0) {
    *failure = "no two views share " + std::to_string(kMinCommon) + " tracks";
    return std::nullopt;
  }
  std::vector<cv::Point2d> p0, p1;
  std::vector<size_t> pair_tracks;
  for (size_t t = 0; t < tracks.size(); ++t) {
    const auto* a = ray_in(t, reference);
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
  rec.placed[reference] = rec.placed[partner] = true;
  rec.fixed_view = reference;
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
      if (first < 0 || first == last || !rays.at(t, kf).allFinite() || !rays.at(t, kl).allFinite()) continue;
      Eigen::Vector3d X;
      if (triangulate_midpoint(centre_of(first), direction_of(first, rays.at(t, kf)), centre_of(last),
                               direction_of(last, rays.at(t, kl)), &X)) {
        rec.state.points[t] = X;
        rec.triangulated[t] = true;
      }
    }
  };
  triangulate_new();

  // Views in order of their distance from the reference, in passes while a pass places one.
  std::vector<int> order;
  for (int v = 0; v < n_views; ++v) order.push_back(v);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return std::abs(a - reference) < std::abs(b - reference); });
  int next_adjustment = 6;
  for (bool progress = true; progress;) {
   progress = false;
   for (int v : order) {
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
    // The nearest placed view's pose as the guess: video views are close.
    int prev = reference;
    for (int u = 0; u < n_views; ++u)
      if (rec.placed[u] && std::abs(u - v) < std::abs(prev - v)) prev = u;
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
    progress = true;
    triangulate_new();
    // Incremental adjustments (λ and f free) as the placed views grow by half: a chain of PnP
    // placements under the assumed λ0, f0 drifts, and the final adjustment alone does not bring
    // a long drifted chain back.
    const int n_placed = static_cast<int>(std::count(rec.placed.begin(), rec.placed.end(), true));
    if (n_placed >= next_adjustment) {
      next_adjustment = std::max(n_placed + 2, n_placed * 3 / 2);
      const auto obs = observations_within(tracks, rec, rec.state, frame, kMaxStartErrorPx);
      if (obs.size() < 50) continue;
      BundleOptions b = adjust;
      b.covariance = false;
      b.max_iterations = 30;
      b.fixed_view = reference;
      b.scale_view = partner;
      // The first views hold the assumed intrinsics: λ and f of a short, narrow chain wander.
      const bool hold = n_placed < kHoldIntrinsicsViews;
      b.fit_lambda = b.fit_lambda && !hold;
      b.fit_focal = b.fit_focal && !hold;
      const BundleResult ba = bundle_adjust(obs, rec.state, b);
      if (!ba.usable) continue;
      rec.state = ba.state;
      rays.compute(rec.state.lambda, rec.state.focal);
      px_per_ray = frame.scale * rec.state.focal;
    }
   }
  }
  const int n_placed = static_cast<int>(std::count(rec.placed.begin(), rec.placed.end(), true));
  if (n_placed < 3) {
    *failure = "fewer than three views could be placed";
    return std::nullopt;
  }

  rec.observations = observations_within(tracks, rec, rec.state, frame, kMaxStartErrorPx);
  return rec;
}

std::optional<InitialReconstruction> initial_rotations(const std::vector<Track>& tracks, int n_views,
                                                       const ImageFrame& frame, double lambda0, double focal0,
                                                       std::string* failure) {
  TrackRays rays(tracks, frame, /*unit=*/true);
  rays.compute(lambda0, focal0);
  const auto ray_in = [&](size_t t, int view) { return rays.in(t, view); };
  InitialReconstruction rec = empty_reconstruction(n_views, tracks.size(), lambda0, focal0);
  rec.rotation_only = true;
  int first = -1;
  for (int v = 0; v < n_views; ++v) {
    // The nearest placed view before v with enough common rays.
    for (int u = v - 1; u >= 0 && u >= v - 3 && !rec.placed[v]; --u) {
      if (!rec.placed[u]) continue;
      std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> common;  // (in u, in v)
      for (size_t t = 0; t < tracks.size(); ++t) {
        const auto* a = ray_in(t, u);
        const auto* b = ray_in(t, v);
        if (a && b) common.emplace_back(*a, *b);
      }
      if (static_cast<int>(common.size()) < kMinCommon) continue;
      Eigen::Matrix3d R_rel = Eigen::Matrix3d::Identity();
      double cut = std::numeric_limits<double>::infinity();
      for (int pass = 0; pass < 2; ++pass) {
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // Σ b aᵀ over the kept pairs: R = argmax tr(Rᵀ M)
        for (const auto& [a, b] : common)
          if ((R_rel * a - b).norm() <= cut) M += b * a.transpose();
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
        R_rel = svd.matrixU() * D * svd.matrixV().transpose();
        std::vector<double> err;
        for (const auto& [a, b] : common) err.push_back((R_rel * a - b).norm());
        std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
        cut = 3.0 * err[err.size() / 2] + 1e-9;
      }
      rec.state.poses[v].rotation = angle_axis_of(R_rel * rotation_of(rec.state.poses[u].rotation));
      rec.placed[v] = true;
    }
    if (!rec.placed[v] && first < 0) {
      // The first view (or one after a break the chain cannot cross) starts at the identity.
      bool any = false;
      for (int u = 0; u < v; ++u) any = any || rec.placed[u];
      if (!any) {
        rec.placed[v] = true;
        first = v;
      }
    }
  }
  if (first < 0 || std::count(rec.placed.begin(), rec.placed.end(), true) < 3) {
    *failure = "fewer than three views could be placed";
    return std::nullopt;
  }
  rec.fixed_view = first;
  rec.scale_view = first;
  for (size_t t = 0; t < tracks.size(); ++t) {
    const auto& obs = tracks[t].observations;
    for (size_t k = 0; k < obs.size(); ++k)
      if (rec.placed[obs[k].view] && rays.at(t, k).allFinite()) {
        rec.state.points[t] = rotation_of(rec.state.poses[obs[k].view].rotation).transpose() * rays.at(t, k);
        rec.triangulated[t] = true;
        break;
      }
  }
  rec.observations = observations_within(tracks, rec, rec.state, frame, kMaxStartErrorPx);
  return rec;
}

}  // namespace radmatch
