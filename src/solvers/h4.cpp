// H4 in closed form through the projective basis of each image (Hartley & Zisserman §2.3,
// the "four points to the canonical frame" construction), with no linear solve.
//
// For points p1..p4 of one image with no three collinear, P = [p1 p2 p3] and c = P⁻¹p4, the
// matrix A = P diag(c) maps e1, e2, e3, e1+e2+e3 to p1, p2, p3, p4. With B built the same way
// from q1..q4 in image 2, H = B A⁻¹ = Q diag(d) diag(c)⁻¹ P⁻¹. By Cramer's rule
//   c_i = C_i / D,  C_1 = p4·(p2×p3), C_2 = p4·(p3×p1), C_3 = p4·(p1×p2),  D = p1·(p2×p3),
// and the rows of P⁻¹ are (p2×p3)ᵀ/D, (p3×p1)ᵀ/D, (p1×p2)ᵀ/D. Likewise d_i = E_i / E in image 2.
// Dropping global scalars,  H ~ Σ_i (E_i / C_i) q_i (p_j×p_k)ᵀ,  and multiplying by C1C2C3 makes
// it division-free. Three collinear points make one of D, C_i (or E, E_i) vanish.
#include "solvers/h4.h"

#include <Eigen/Geometry>
#include <cmath>

namespace radmatch {
namespace {

// |det(a, b, c)| relative to |a||b||c|: the sine-like measure of how far from collinear three
// homogeneous points are. Points with w = 1 have norms in [1, ~1.8], so a fixed bound is fine.
constexpr double kCollinear = 1e-10;

bool non_collinear(double det, double norm_a, double norm_b, double norm_c) {
  return std::abs(det) > kCollinear * norm_a * norm_b * norm_c;
}

}  // namespace

int h4(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
       std::vector<TwoViewModel>* models) {
  models->clear();
  if (x1.size() < 4 || x2.size() < 4) return 0;

  Eigen::Vector3d p[4], q[4];
  double np[4], nq[4];
  for (int i = 0; i < 4; ++i) {
    p[i] = x1[i].homogeneous();
    q[i] = x2[i].homogeneous();
    np[i] = p[i].norm();
    nq[i] = q[i].norm();
  }
  // Image 1: rows of adj(P) and the four determinants.
  const Eigen::Vector3d r1 = p[1].cross(p[2]), r2 = p[2].cross(p[0]), r3 = p[0].cross(p[1]);
  const double D = p[0].dot(r1), C1 = p[3].dot(r1), C2 = p[3].dot(r2), C3 = p[3].dot(r3);
  // Image 2: only the determinants are needed.
  const Eigen::Vector3d s1 = q[1].cross(q[2]), s2 = q[2].cross(q[0]), s3 = q[0].cross(q[1]);
  const double E = q[0].dot(s1), E1 = q[3].dot(s1), E2 = q[3].dot(s2), E3 = q[3].dot(s3);

  if (!non_collinear(D, np[0], np[1], np[2]) || !non_collinear(C1, np[3], np[1], np[2]) ||
      !non_collinear(C2, np[3], np[2], np[0]) || !non_collinear(C3, np[3], np[0], np[1]) ||
      !non_collinear(E, nq[0], nq[1], nq[2]) || !non_collinear(E1, nq[3], nq[1], nq[2]) ||
      !non_collinear(E2, nq[3], nq[2], nq[0]) || !non_collinear(E3, nq[3], nq[0], nq[1]))
    return 0;

  const double w1 = E1 * C2 * C3, w2 = E2 * C1 * C3, w3 = E3 * C1 * C2;
  Eigen::Matrix3d H = (w1 * q[0]) * r1.transpose() + (w2 * q[1]) * r2.transpose() +
                      (w3 * q[2]) * r3.transpose();
  const double n = H.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return 0;
  H /= n;
  if (!H.allFinite()) return 0;
  models->push_back({H, 0.0, 0.0});
  return 1;
}

}  // namespace radmatch
