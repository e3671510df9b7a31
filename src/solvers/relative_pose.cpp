// Pose from E (relative_pose.h). Each correspondence is triangulated by the two depths d1, d2
// that minimise |d2 r2 − (d1 R r1 + t)| (the midpoint method's normal equations, 2×2); it
// counts for a candidate when both depths are positive.
#include "solvers/relative_pose.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace radmatch {
namespace {

bool in_front(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& r1,
              const Eigen::Vector3d& r2) {
  const Eigen::Vector3d a = R * r1;  // d1 a − d2 r2 = −t
  const double aa = a.dot(a), ab = a.dot(r2), bb = r2.dot(r2);
  const double at = a.dot(t), bt = r2.dot(t);
  const double det = aa * bb - ab * ab;
  if (!(std::abs(det) > 1e-14 * aa * bb)) return false;  // parallel rays: no depth
  const double d1 = (-at * bb + ab * bt) / det;
  const double d2 = (aa * bt - ab * at) / det;
  return d1 > 0.0 && d2 > 0.0;
}

}  // namespace

int pose_from_essential(const Eigen::Matrix3d& E, std::span<const Eigen::Vector3d> rays1,
                        std::span<const Eigen::Vector3d> rays2, RelativePose* pose) {
  if (!E.allFinite()) return 0;
  const size_t n = std::min(rays1.size(), rays2.size());
  for (size_t i = 0; i < n; ++i)
    if (!rays1[i].allFinite() || !rays2[i].allFinite()) return 0;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-10 * s(0))) return 0;
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0.0) U.col(2) = -U.col(2);  // E's sign is free: keep U, V rotations
  if (V.determinant() < 0.0) V.col(2) = -V.col(2);
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d Ra = U * W * V.transpose(), Rb = U * W.transpose() * V.transpose();
  const Eigen::Vector3d u3 = U.col(2);
  const RelativePose candidates[4] = {{Ra, u3}, {Ra, -u3}, {Rb, u3}, {Rb, -u3}};
  int best = 0, best_count = -1;
  for (int c = 0; c < 4; ++c) {
    int count = 0;
    for (size_t i = 0; i < n; ++i) count += in_front(candidates[c].R, candidates[c].t, rays1[i], rays2[i]);
    if (count > best_count) best = c, best_count = count;
  }
  *pose = candidates[best];
  return best_count;
}

int pose_from_essential(const Eigen::Matrix3d& E, std::span<const Eigen::Vector2d> x1,
                        std::span<const Eigen::Vector2d> x2, double focal1, double focal2, RelativePose* pose) {
  if (!(focal1 > 0.0) || !(focal2 > 0.0) || !std::isfinite(focal1) || !std::isfinite(focal2)) return 0;
  const size_t n = std::min(x1.size(), x2.size());
  std::vector<Eigen::Vector3d> r1(n), r2(n);
  for (size_t i = 0; i < n; ++i) {
    r1[i] = Eigen::Vector3d(x1[i].x() / focal1, x1[i].y() / focal1, 1.0);
    r2[i] = Eigen::Vector3d(x2[i].x() / focal2, x2[i].y() / focal2, 1.0);
  }
  return pose_from_essential(E, std::span<const Eigen::Vector3d>(r1), std::span<const Eigen::Vector3d>(r2), pose);
}

}  // namespace radmatch
