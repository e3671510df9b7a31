#include "robust/degeneracy.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "camera/division_model.h"
#include "geometry/matrix3.h"
#include "geometry/pixel_error.h"
#include "robust/ransac.h"
#include "robust/sampler.h"

namespace radmatch {
namespace {

// The lifted point, or false where the division model is undefined (as the residuals say).
bool lifted(const Eigen::Vector2d& x, double lambda, Eigen::Vector3d* p) {
  const double r2 = x.squaredNorm();
  if (!(1.0 + lambda * r2 > 0.0) || lambda * r2 > 1.0) return false;
  *p = lift(x, lambda);
  return true;
}

// The least-squares H (DLT, p2 × H p1 = 0 on the lifted points, each row of unit norm) of the
// listed correspondences; nullopt when fewer than 5 or the result is singular.
std::optional<Eigen::Matrix3d> fit_homography(const TwoViewData& data, std::span<const int> idx, double lambda1,
                                              double lambda2) {
  if (idx.size() < 5) return std::nullopt;
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Vector3d p1, p2;
  for (int i : idx) {
    if (!lifted(data.x1[i], lambda1, &p1) || !lifted(data.x2[i], lambda2, &p2)) continue;
    p1.normalize();
    p2.normalize();
    Eigen::Matrix<double, 9, 1> r1, r2;  // rows of p2 × (H p1) for vec(H) row-major
    r1 << Eigen::Vector3d::Zero(), -p2.z() * p1, p2.y() * p1;
    r2 << p2.z() * p1, Eigen::Vector3d::Zero(), -p2.x() * p1;
    AtA.noalias() += r1 * r1.transpose() + r2 * r2.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 9, 1> h = eig.eigenvectors().col(0);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  if (!H.allFinite() || !(std::abs(H.determinant()) > 1e-12)) return std::nullopt;
  return Eigen::Matrix3d(H / H.norm());
}

}  // namespace

std::optional<Eigen::Matrix3d> homography_from_fundamental(const Eigen::Matrix3d& F,
                                                           const std::array<Eigen::Vector3d, 3>& p1,
                                                           const std::array<Eigen::Vector3d, 3>& p2) {
  // e′ spans F's left null space: Fᵀe′ = 0 makes it orthogonal to every column of F, so for a
  // rank-2 F it is the cross product of two columns; the largest of the three products is the
  // best conditioned (two columns may be nearly parallel).
  const Eigen::Vector3d c0 = F.col(0).cross(F.col(1)), c1 = F.col(0).cross(F.col(2)), c2 = F.col(1).cross(F.col(2));
  Eigen::Vector3d e = c0;
  if (c1.squaredNorm() > e.squaredNorm()) e = c1;
  if (c2.squaredNorm() > e.squaredNorm()) e = c2;
  if (!(e.squaredNorm() > 1e-300)) return std::nullopt;
  e.normalize();
  const Eigen::Matrix3d A = skew(e) * F;
  Eigen::Matrix3d M;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d n1 = p2[i].cross(A * p1[i]), n2 = p2[i].cross(e);
    const double d = n2.squaredNorm();
    if (!(d > 1e-24 * p2[i].squaredNorm())) return std::nullopt;
    b[i] = n1.dot(n2) / d;
    M.row(i) = p1[i].transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix3d H = A - e * lu.solve(b).transpose();
  const double norm = H.norm();
  if (!std::isfinite(norm) || !(norm > 0.0)) return std::nullopt;
  return Eigen::Matrix3d(H / norm);
}

std::optional<SamplePlane> find_sample_plane(const TwoViewModel& f, std::span<const Eigen::Vector2d> x1,
                                             std::span<const Eigen::Vector2d> x2, double s1, double s2,
                                             double threshold_px) {
  if (x1.size() != 7 || x2.size() != 7) return std::nullopt;
  std::array<Eigen::Vector3d, 7> q1, q2;
  std::array<bool, 7> valid;
  for (int i = 0; i < 7; ++i) valid[i] = lifted(x1[i], f.lambda1, &q1[i]) && lifted(x2[i], f.lambda2, &q2[i]);
  const double t2 = threshold_px * threshold_px;
  std::optional<SamplePlane> best;
  for (int k = 0; k < static_cast<int>(kDegensacTriplets.size()); ++k) {
    const auto& tri = kDegensacTriplets[k];
    if (!valid[tri[0]] || !valid[tri[1]] || !valid[tri[2]]) continue;
    const auto H = homography_from_fundamental(f.M, {q1[tri[0]], q1[tri[1]], q1[tri[2]]},
                                               {q2[tri[0]], q2[tri[1]], q2[tri[2]]});
    if (!H) continue;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(*H);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix3d Hinv = lu.inverse();
    int consistent = 0;
    for (int i = 0; i < 7; ++i)
      if (h_transfer_distance2(*H, Hinv, f.lambda1, f.lambda2, x1[i], x2[i], s1, s2) < t2) ++consistent;
    if (consistent >= 5 && (!best || consistent > best->consistent)) best = SamplePlane{*H, Hinv, consistent, k};
    if (best && best->consistent == 7) break;
  }
  return best;
}

std::optional<Eigen::Matrix3d> fundamental_from_plane_parallax(const Eigen::Matrix3d& H, const Eigen::Vector3d& a1,
                                                               const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                                                               const Eigen::Vector3d& b2) {
  const Eigen::Vector3d la = (H * a1).normalized().cross(a2.normalized());
  const Eigen::Vector3d lb = (H * b1).normalized().cross(b2.normalized());
  const Eigen::Vector3d e = la.cross(lb);
  // A point on the plane has H a1 ~ a2 and no line; coincident lines no intersection.
  if (!(la.squaredNorm() > 1e-24) || !(lb.squaredNorm() > 1e-24) ||
      !(e.squaredNorm() > 1e-20 * la.squaredNorm() * lb.squaredNorm()))
    return std::nullopt;
  const Eigen::Matrix3d F = skew(e.normalized()) * H;
  const double norm = F.norm();
  if (!std::isfinite(norm) || !(norm > 0.0)) return std::nullopt;
  return Eigen::Matrix3d(F / norm);
}

std::optional<TwoViewModel> complete_by_parallax(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_inverse,
                                                 double lambda1, double lambda2, const TwoViewData& data,
                                                 const ParallaxOptions& o, std::mt19937_64& rng,
                                                 std::vector<int>* scratch) {
  std::vector<int>& off = *scratch;
  const double th2 = o.h_threshold_px * o.h_threshold_px, tf2 = o.f_threshold_px * o.f_threshold_px;
  Eigen::Vector3d p1, p2;
  // The plane's H, refitted on its inliers (o.refits rounds): the sample's H, from three noisy
  // points, transfers the rest of the plane less well, and every plane point it misses dilutes
  // the parallax candidates.
  Eigen::Matrix3d Hp = H, Hp_inv = H_inverse;
  std::vector<int> on;
  for (int round = 0;; ++round) {
    off.clear();
    on.clear();
    for (int i = 0; i < data.size(); ++i) {
      if (!lifted(data.x1[i], lambda1, &p1) || !lifted(data.x2[i], lambda2, &p2)) continue;
      if (h_transfer_distance2(Hp, Hp_inv, lambda1, lambda2, data.x1[i], data.x2[i], data.s1, data.s2) < th2)
        on.push_back(i);
      else
        off.push_back(i);
    }
    if (round == o.refits) break;
    const auto refit = fit_homography(data, on, lambda1, lambda2);
    if (!refit) break;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(*refit);
    if (!lu.isInvertible()) break;
    Hp = *refit;
    Hp_inv = lu.inverse();
  }
  const int n = static_cast<int>(off.size());
  if (n < 2) return std::nullopt;
  std::optional<TwoViewModel> best;
  int best_support = 0;
  int needed = o.max_pairs;
  std::array<int, 2> pick;
  for (int draw = 0; draw < needed; ++draw) {
    draw_distinct(rng, n, pick);
    const int a = off[pick[0]], b = off[pick[1]];
    const auto F = fundamental_from_plane_parallax(Hp, lift(data.x1[a], lambda1), lift(data.x2[a], lambda2),
                                                   lift(data.x1[b], lambda1), lift(data.x2[b], lambda2));
    if (!F) continue;
    int support = 0;
    for (int j = 0; j < n; ++j) {
      if (support + (n - j) <= best_support) break;  // cannot beat the best any more
      const int i = off[j];
      if (f_distance2(*F, lambda1, lambda2, data.x1[i], data.x2[i], data.s1, data.s2) < tf2) ++support;
    }
    if (support <= best_support) continue;
    best_support = support;
    best = TwoViewModel{*F, lambda1, lambda2};
    // Pairs needed to draw two off-plane inliers with the confidence, at the best's ratio.
    needed = ransac_iterations_needed(support, n, 2, o.confidence, o.max_pairs);
  }
  return best;
}

}  // namespace radmatch
