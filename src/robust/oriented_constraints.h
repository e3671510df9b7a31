// Oriented constraints on a minimal sample's model: what a scene in front of both cameras
// allows, checked before the model is scored against all correspondences.
//
// F: the oriented epipolar constraint (Chum, Werner, Matas, "Epipolar geometry estimation via
// RANSAC benefits from the oriented epipolar constraint", ICPR 2004): for a scene point in
// front of both cameras, the rays q1 and q2 of its images (positive last coordinate) satisfy
// e2 × q2 ~ F q1 with a positive factor, the same for every point of the scene (F and the
// epipole e2 fix its sign once). A sample whose points disagree in that sign cannot all be
// images of points in front of the cameras under F, so F is not the scene's: such a
// hypothesis needs no scoring. Exact for noise-free data and the scene's λ's; a minimal fit
// to noisy points, or at λ's that are not the lens's, can put a point near an epipole on the
// wrong side, hence `minority` below.
//
// The rays are the lifted points (camera/division_model.h: lift, (x, 1 + λ|x|²)); a ray's last
// coordinate is positive where the division model sees the point in front of the camera.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <span>

#include "camera/division_model.h"

namespace radmatch {

// Whether the correspondences (x1[i], x2[i]) (distorted normalised points, the division
// model's λ1 and λ2) lie on one side of F's orientation, all but at most `minority` of them.
// True when F's left epipole is undefined (rank < 2); a vanishing product counts for neither
// side: the check only rejects what it can prove.
inline bool epipolar_orientation_consistent(const Eigen::Matrix3d& F, double lambda1, double lambda2,
                                            std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                                            int minority = 0) {
  // e2: Fᵀ e2 = 0, the cross product of the two columns of F farthest from parallel.
  const Eigen::Vector3d c0 = F.col(0), c1 = F.col(1), c2 = F.col(2);
  Eigen::Vector3d e = c0.cross(c1);
  for (const Eigen::Vector3d& cand : {c0.cross(c2), c1.cross(c2)})
    if (cand.squaredNorm() > e.squaredNorm()) e = cand;
  if (!(e.squaredNorm() > 0.0)) return true;
  int positive = 0, negative = 0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d q1 = lift(x1[i], lambda1), q2 = lift(x2[i], lambda2);
    if (!(q1.z() > 0.0) || !(q2.z() > 0.0)) return false;  // no ray in front of the camera
    const double s = e.cross(q2).dot(F * q1);
    positive += s > 0.0;
    negative += s < 0.0;
  }
  return std::min(positive, negative) <= minority;
}

// H: for points of a plane in front of both cameras, H q1 = k q2 with factors k of one sign
// (the ratio of the point's depths, times a constant). A 4-point H fits its sample exactly,
// so the sign of k = (H q1)·q2 is exact for each sample point; a sample that needs both signs
// is no view of one plane from two cameras (the plane would pass between a camera and some of
// the points, or the points are mirrored). True when every factor has one sign (zeros ignored).
inline bool homography_orientation_consistent(const Eigen::Matrix3d& H, double lambda1, double lambda2,
                                              std::span<const Eigen::Vector2d> x1,
                                              std::span<const Eigen::Vector2d> x2) {
  bool positive = false, negative = false;
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d q1 = lift(x1[i], lambda1), q2 = lift(x2[i], lambda2);
    if (!(q1.z() > 0.0) || !(q2.z() > 0.0)) return false;  // no ray in front of the camera
    const double k = (H * q1).dot(q2);
    positive |= k > 0.0;
    negative |= k < 0.0;
  }
  return !(positive && negative);
}

}  // namespace radmatch
