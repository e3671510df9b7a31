// Rotations as angle-axis vectors (the bundle adjustment's parameters, Ceres's convention):
// the rotation by |a| radians about a/|a|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace radmatch {

inline Eigen::Matrix3d rotation_of(const Eigen::Vector3d& angle_axis) {
  const double angle = angle_axis.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, angle_axis / angle).toRotationMatrix();
}

inline Eigen::Vector3d angle_axis_of(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace radmatch
