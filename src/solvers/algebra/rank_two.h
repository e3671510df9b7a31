// F projected onto the rank-2 matrices (its smallest singular value zeroed: the nearest in
// Frobenius norm) and scaled to unit Frobenius norm; nothing when F is not finite or zero.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <optional>

namespace radmatch::algebra {

inline std::optional<Eigen::Matrix3d> unit_rank_two(const Eigen::Matrix3d& F) {
  if (!F.allFinite()) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = svd.singularValues();
  sv(2) = 0.0;
  const Eigen::Matrix3d R = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
  const double n = R.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return std::nullopt;
  return R / n;
}

}  // namespace radmatch::algebra
