// The ten cubic constraints that make a 3 × 3 matrix essential (Nistér 2004, eqs. 11–12;
// Philip 1996): det E = 0 and 2EEᵀE − tr(EEᵀ)E = 0, shared by the solvers that impose them.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace radmatch {

// det E, then the entries of 2EEᵀE − tr(EEᵀ)E row by row.
inline Eigen::Matrix<double, 10, 1> essential_constraints(const Eigen::Matrix3d& E) {
  const Eigen::Matrix3d EEt = E * E.transpose();
  const Eigen::Matrix3d T = 2.0 * EEt * E - EEt.trace() * E;
  Eigen::Matrix<double, 10, 1> c;
  c(0) = E.determinant();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c(1 + 3 * i + j) = T(i, j);
  return c;
}

}  // namespace radmatch
