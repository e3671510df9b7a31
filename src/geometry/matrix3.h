// Small 3 × 3 matrix pieces every layer uses: the cross-product matrix, the adjugate, the
// projection onto the rank-2 matrices of unit norm, and the passage between E and F for known
// focal lengths.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <cmath>
#include <optional>

namespace radmatch {

// [w]×, with [w]× v = w × v.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return S;
}

// adj(M), with M adj(M) = det(M) I: its columns are m2 × m3, m3 × m1 and m1 × m2 for the rows
// m_i of M. M⁻¹ up to scale, and defined where M is singular.
inline Eigen::Matrix3d adjugate(const Eigen::Matrix3d& M) {
  Eigen::Matrix3d A;
  A.col(0) = M.row(1).cross(M.row(2));
  A.col(1) = M.row(2).cross(M.row(0));
  A.col(2) = M.row(0).cross(M.row(1));
  return A;
}

// M's nearest rank-2 matrix in Frobenius norm (the smallest singular value zeroed), scaled to
// unit Frobenius norm; nothing when M is not finite or has rank < 1.
inline std::optional<Eigen::Matrix3d> unit_rank_two(const Eigen::Matrix3d& M) {
  if (!M.allFinite()) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  const double n = std::hypot(s(0), s(1));
  if (!(n > 0.0) || !std::isfinite(n)) return std::nullopt;
  const Eigen::Matrix3d R = svd.matrixU() * Eigen::Vector3d(s(0) / n, s(1) / n, 0.0).asDiagonal() * svd.matrixV().transpose();
  if (!R.allFinite()) return std::nullopt;
  return R;
}

// F = K2⁻ᵀ E K1⁻¹ on the lifted points (x_n, y_n, 1 + λ|x_n|²), K⁻¹ = diag(1/f, 1/f, 1) with f
// in normalised units (f_px / s); unit Frobenius norm. E and F have the same rank.
inline Eigen::Matrix3d fundamental_from_essential(const Eigen::Matrix3d& E, double f1, double f2) {
  const Eigen::Matrix3d F = Eigen::Vector3d(1.0 / f2, 1.0 / f2, 1.0).asDiagonal() * E *
                            Eigen::Vector3d(1.0 / f1, 1.0 / f1, 1.0).asDiagonal();
  return F / F.norm();
}

// E = K2ᵀ F K1, the inverse passage (not normalised).
inline Eigen::Matrix3d essential_from_fundamental(const Eigen::Matrix3d& F, double f1, double f2) {
  return Eigen::Vector3d(f2, f2, 1.0).asDiagonal() * F * Eigen::Vector3d(f1, f1, 1.0).asDiagonal();
}

}  // namespace radmatch
