// The relative pose of two calibrated cameras from their essential matrix (Hartley & Zisserman
// §9.6.2, Result 9.19): E = U diag(1, 1, 0) Vᵀ gives the four candidates (U W Vᵀ or U Wᵀ Vᵀ,
// ±u3); the one that puts the triangulated correspondences in front of both cameras (cheirality)
// is the pose. Conventions of e5.h: r2ᵀ E r1 = 0 on the calibrated rays, E ~ [t]×R for
// X2 = R X1 + t.
#pragma once

#include <Eigen/Core>
#include <span>

namespace radmatch {

struct RelativePose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // X2 = R X1 + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // unit length (the scale is not observable)
};

// Decomposes E (any scale; it is projected onto the essential matrices by its SVD) and picks the
// candidate with the most correspondences triangulated at positive depth in both cameras (ties:
// the first of the four). Returns that
// count (0 if E or the rays are not finite, or E has rank < 2: then *pose is untouched).
int pose_from_essential(const Eigen::Matrix3d& E, std::span<const Eigen::Vector3d> rays1,
                        std::span<const Eigen::Vector3d> rays2, RelativePose* pose);

// The same on normalised points with focal lengths in normalised units (rays (x_n/f, 1)).
int pose_from_essential(const Eigen::Matrix3d& E, std::span<const Eigen::Vector2d> x1,
                        std::span<const Eigen::Vector2d> x2, double focal1, double focal2, RelativePose* pose);

}  // namespace radmatch
