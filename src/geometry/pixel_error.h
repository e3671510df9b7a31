// The inlier errors of radmatch, in pixels of the distorted (original) images.
//
// F (Fitzgibbon 2001 §7, with the printed ε read as intended): undistort both points,
// correct them to the epipolar constraint, distort the corrected points again and take their
// offsets from the observed points: r = (s1(x̂1 − x1), s2(x̂2 − x2)), ε = |r|² (details and
// the first-order form at f_residuals). Undistorting alone and measuring there would be
// wrong: a large positive λ would shrink every error.
// H: transfer x1 → undistort λ1 → H → distort λ2, compared with x2, and back through H⁻¹:
//   r = (s2(T(x1) − x2), s1(T⁻¹(x2) − x1)), the residuals the refinement minimises.
// The distance compared with a user's threshold is √ε for F; for H the first-order geometric
// error (h_distance2), which equals the RMS of the two transfer errors near the identity.
// Points outside the model's domain (beyond the singular radius, the fold, or mapped to
// infinity) have no residual: the functions return false.
//
// Templated on the scalar so that Ceres can differentiate the very same code.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/matrix3.h"

namespace radmatch {

namespace pixel_error_detail {
using std::sqrt;

template <typename T>
bool undistort(const Eigen::Matrix<T, 2, 1>& x, const T& lambda, Eigen::Matrix<T, 2, 1>* p) {
  const T r2 = x.squaredNorm();
  const T d = T(1.0) + lambda * r2;
  if (!(d > T(0.0))) return false;
  if (lambda > T(0.0) && lambda * r2 > T(1.0)) return false;
  *p = x / d;
  return true;
}

template <typename T>
bool distort(const Eigen::Matrix<T, 2, 1>& p, const T& lambda, Eigen::Matrix<T, 2, 1>* x) {
  const T disc = T(1.0) - T(4.0) * lambda * p.squaredNorm();
  if (!(disc > T(0.0))) return false;
  *x = p * (T(2.0) / (T(1.0) + sqrt(disc)));
  return true;
}

template <typename T>
bool transfer(const Eigen::Matrix<T, 3, 3>& H, const Eigen::Matrix<T, 2, 1>& x, const T& lambda_from,
              const T& lambda_to, Eigen::Matrix<T, 2, 1>* y) {
  Eigen::Matrix<T, 2, 1> p;
  if (!undistort(x, lambda_from, &p)) return false;
  const Eigen::Matrix<T, 3, 1> q = H * Eigen::Matrix<T, 3, 1>(p.x(), p.y(), T(1.0));
  using std::abs;
  if (!(abs(q.z()) > T(1e-12) * (abs(q.x()) + abs(q.y())))) return false;
  return distort(Eigen::Matrix<T, 2, 1>(q.x() / q.z(), q.y() / q.z()), lambda_to, y);
}

}  // namespace pixel_error_detail

// x1, x2: normalised distorted points; s1, s2: the images' scales (pixels per unit).
//
// The correction is first order (Sampson) and done in the metric of the distorted pixels:
// with p_i = u(x_i) the undistorted points and e = (p2, 1)ᵀ F (p1, 1), the gradient of e with
// respect to the observed pixels is g_i = J_iᵀ ∇_{p_i} e / s_i, J_i = ∂p_i/∂x_i the Jacobian
// of the undistortion, and the corrected points are x̂_i = x_i − e g_i / (|g1|² + |g2|²) in
// pixels: the undistort → correct → redistort of Fitzgibbon §7 to first order. Correcting in
// undistorted coordinates and redistorting instead splits the correction by the undistorted
// image's metric: under σ = 0.5 px of noise with λ1 = −0.2, λ2 = −0.6 its RMS comes out
// 0.62 px, a biased inlier test and a biased refinement; this one gives σ.
template <typename T>
bool f_residuals(const Eigen::Matrix<T, 3, 3>& F, const T& lambda1, const T& lambda2, const Eigen::Vector2d& x1,
                 const Eigen::Vector2d& x2, double s1, double s2, T* r) {
  namespace d = pixel_error_detail;
  using V2 = Eigen::Matrix<T, 2, 1>;
  using V3 = Eigen::Matrix<T, 3, 1>;
  const V2 a = x1.cast<T>(), b = x2.cast<T>();
  V2 p1, p2;
  if (!d::undistort(a, lambda1, &p1) || !d::undistort(b, lambda2, &p2)) return false;
  const V3 P1(p1.x(), p1.y(), T(1.0)), P2(p2.x(), p2.y(), T(1.0));
  const V3 l2 = F * P1;              // epipolar line in image 2: ∇_{p2} e
  const V3 l1 = F.transpose() * P2;  // epipolar line in image 1: ∇_{p1} e
  const T e = P2.dot(l2);
  // J = (d·I − 2λ x xᵀ)/d² is symmetric, so Jᵀ v = (d·v − 2λ x (x·v))/d².
  auto pull_back = [](const V2& x, const T& lambda, const V3& l, double s) {
    const T dd = T(1.0) + lambda * x.squaredNorm();
    const V2 v(l.x(), l.y());
    return V2((dd * v - T(2.0) * lambda * x * x.dot(v)) / (dd * dd * T(s)));
  };
  const V2 g1 = pull_back(a, lambda1, l1, s1);
  const V2 g2 = pull_back(b, lambda2, l2, s2);
  const T g2sum = g1.squaredNorm() + g2.squaredNorm();
  if (!(g2sum > T(1e-300))) return false;
  const T k = e / g2sum;
  r[0] = -k * g1.x();
  r[1] = -k * g1.y();
  r[2] = -k * g2.x();
  r[3] = -k * g2.y();
  return true;
}

// f_residuals with its Jacobian in closed form, for the refinement's hot loop (the same values;
// a test checks it against automatic differentiation of f_residuals). J_F (4 × 9, row-major:
// J_F[9·k + 3·i + j] = ∂r_k/∂F_ij) and J_l1, J_l2 (4 each) are the derivatives of r by F's
// entries, λ1 and λ2. With P_i = (p_i, 1), p_i = x_i/d_i, the lines
// l2 = F P1, l1 = Fᵀ P2, e = P2ᵀ F P1 and g_i = M_i v_i, M_i = (d_i I − 2λ_i x_i x_iᵀ)/(d_i² s_i),
// v_i the first two entries of l_i, the residual is r = −(e/G)(g1, g2), G = |g1|² + |g2|²:
//   ∂e/∂F_ij = P2_i P1_j,  ∂v1_j/∂F_ij = P2_i,  ∂v2_i/∂F_ij = P1_j (j, i < 2),
//   ∂p_i/∂λ_i = −x_i|x_i|²/d_i²,  ∂M_i/∂λ_i = ((|x_i|² I − 2 x_i x_iᵀ) − 2|x_i|² N_i/d_i)/(d_i² s_i)
// with N_i = d_i I − 2λ_i x_i x_iᵀ; λ1 moves P1 (so l2, v2, e) and M1, λ2 moves P2 and M2.
inline bool f_residuals_jacobian(const Eigen::Matrix3d& F, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                                 const Eigen::Vector2d& x2, double s1, double s2, double* r, double* J_F,
                                 double* J_l1, double* J_l2) {
  using Eigen::Matrix2d;
  using Eigen::Vector2d;
  using Eigen::Vector3d;
  const double r1 = x1.squaredNorm(), r2 = x2.squaredNorm();
  const double d1 = 1.0 + lambda1 * r1, d2 = 1.0 + lambda2 * r2;
  if (!(d1 > 0.0) || !(d2 > 0.0) || (lambda1 > 0.0 && lambda1 * r1 > 1.0) || (lambda2 > 0.0 && lambda2 * r2 > 1.0))
    return false;
  const Vector3d P1(x1.x() / d1, x1.y() / d1, 1.0), P2(x2.x() / d2, x2.y() / d2, 1.0);
  const Vector3d l2 = F * P1, l1 = F.transpose() * P2;
  const double e = P2.dot(l2);
  const Matrix2d N1 = d1 * Matrix2d::Identity() - 2.0 * lambda1 * x1 * x1.transpose();
  const Matrix2d N2 = d2 * Matrix2d::Identity() - 2.0 * lambda2 * x2 * x2.transpose();
  const double D1 = d1 * d1 * s1, D2 = d2 * d2 * s2;
  const Matrix2d M1 = N1 / D1, M2 = N2 / D2;
  const Vector2d v1 = l1.head<2>(), v2 = l2.head<2>();
  const Vector2d g1 = M1 * v1, g2 = M2 * v2;
  const double G = g1.squaredNorm() + g2.squaredNorm();
  if (!(G > 1e-300)) return false;
  const double k = e / G;
  r[0] = -k * g1.x();
  r[1] = -k * g1.y();
  r[2] = -k * g2.x();
  r[3] = -k * g2.y();
  // One parameter's derivatives of e, g1, g2 give its column of ∂r.
  auto column = [&](double de, const Vector2d& dg1, const Vector2d& dg2, double* out, int stride) {
    const double dG = 2.0 * (g1.dot(dg1) + g2.dot(dg2));
    const double dk = (de * G - e * dG) / (G * G);
    out[0 * stride] = -(dk * g1.x() + k * dg1.x());
    out[1 * stride] = -(dk * g1.y() + k * dg1.y());
    out[2 * stride] = -(dk * g2.x() + k * dg2.x());
    out[3 * stride] = -(dk * g2.y() + k * dg2.y());
  };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Vector2d dv1 = j < 2 ? Vector2d(j == 0 ? P2(i) : 0.0, j == 1 ? P2(i) : 0.0) : Vector2d::Zero();
      const Vector2d dv2 = i < 2 ? Vector2d(i == 0 ? P1(j) : 0.0, i == 1 ? P1(j) : 0.0) : Vector2d::Zero();
      column(P2(i) * P1(j), M1 * dv1, M2 * dv2, J_F + 3 * i + j, 9);
    }
  // λ1: P1 moves (l2, v2, e), and M1.
  {
    const Vector3d dP1(-x1.x() * r1 / (d1 * d1), -x1.y() * r1 / (d1 * d1), 0.0);
    const Vector3d dl2 = F * dP1;
    const Matrix2d dM1 = ((r1 * Matrix2d::Identity() - 2.0 * x1 * x1.transpose()) - 2.0 * r1 * N1 / d1) / D1;
    column(P2.dot(dl2), dM1 * v1, M2 * dl2.head<2>(), J_l1, 1);
  }
  // λ2: P2 moves (l1, v1, e), and M2.
  {
    const Vector3d dP2(-x2.x() * r2 / (d2 * d2), -x2.y() * r2 / (d2 * d2), 0.0);
    const Vector3d dl1 = F.transpose() * dP2;
    const Matrix2d dM2 = ((r2 * Matrix2d::Identity() - 2.0 * x2 * x2.transpose()) - 2.0 * r2 * N2 / d2) / D2;
    column(dP2.dot(l2), M1 * dl1.head<2>(), dM2 * v2, J_l2, 1);
  }
  return true;
}

template <typename T>
bool h_residuals(const Eigen::Matrix<T, 3, 3>& H, const Eigen::Matrix<T, 3, 3>& Hinv, const T& lambda1,
                 const T& lambda2, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2,
                 T* r) {
  namespace d = pixel_error_detail;
  using V2 = Eigen::Matrix<T, 2, 1>;
  const V2 a = x1.cast<T>(), b = x2.cast<T>();
  V2 y2, y1;
  if (!d::transfer(H, a, lambda1, lambda2, &y2) || !d::transfer(Hinv, b, lambda2, lambda1, &y1)) return false;
  r[0] = T(s2) * (y2.x() - b.x());
  r[1] = T(s2) * (y2.y() - b.y());
  r[2] = T(s1) * (y1.x() - a.x());
  r[3] = T(s1) * (y1.y() - a.y());
  return true;
}

namespace pixel_error_detail {

// One transfer x → undistort(λ_from) → M → distort(λ_to) with its derivatives: y (2), by the
// product M P (dy_dq, 2 × 3, with P = (p, 1) the undistorted point), by λ_from and by λ_to.
//   u = (q0, q1)/q2, q = M P;  y = c u, c = 2/(1 + w), w = √(1 − 4 λ_to |u|²):
//   ∂y/∂u = c I + u (8 λ_to u / (w (1 + w)²))ᵀ,  ∂y/∂λ_to = u · 4|u|² / (w (1 + w)²);
//   ∂p/∂λ_from = −x |x|² / d², d = 1 + λ_from |x|².
struct TransferJacobian {
  Eigen::Vector2d y;
  Eigen::Vector3d P;
  Eigen::Matrix<double, 2, 3> dy_dq;
  Eigen::Vector2d dy_dlambda_from, dy_dlambda_to;
};

inline bool transfer_jacobian(const Eigen::Matrix3d& M, const Eigen::Vector2d& x, double lambda_from,
                              double lambda_to, TransferJacobian* t) {
  const double r = x.squaredNorm(), d = 1.0 + lambda_from * r;
  if (!(d > 0.0) || (lambda_from > 0.0 && lambda_from * r > 1.0)) return false;
  t->P = Eigen::Vector3d(x.x() / d, x.y() / d, 1.0);
  const Eigen::Vector3d q = M * t->P;
  if (!(std::abs(q.z()) > 1e-12 * (std::abs(q.x()) + std::abs(q.y())))) return false;
  const Eigen::Vector2d u(q.x() / q.z(), q.y() / q.z());
  const double disc = 1.0 - 4.0 * lambda_to * u.squaredNorm();
  if (!(disc > 0.0)) return false;
  const double w = std::sqrt(disc), c = 2.0 / (1.0 + w), k = 1.0 / (w * (1.0 + w) * (1.0 + w));
  t->y = c * u;
  const Eigen::Matrix2d dy_du = c * Eigen::Matrix2d::Identity() + u * (8.0 * lambda_to * k * u).transpose();
  Eigen::Matrix<double, 2, 3> du_dq;
  du_dq << 1.0 / q.z(), 0.0, -q.x() / (q.z() * q.z()), 0.0, 1.0 / q.z(), -q.y() / (q.z() * q.z());
  t->dy_dq = dy_du * du_dq;
  t->dy_dlambda_to = u * (4.0 * u.squaredNorm() * k);
  const Eigen::Vector3d dP(-x.x() * r / (d * d), -x.y() * r / (d * d), 0.0);
  t->dy_dlambda_from = t->dy_dq * (M * dP);
  return true;
}

}  // namespace pixel_error_detail

// h_residuals (with H⁻¹ taken as adj(H), H⁻¹ up to scale) and their Jacobian in closed form,
// for the refinement; a test checks it against automatic differentiation. J_H (4 × 9,
// row-major: J_H[9·k + 3·i + j] = ∂r_k/∂H_ij), J_l1, J_l2 (4 each). The forward transfer depends
// on H through q = H P1 (∂q/∂H_ij = e_i P1_j); the backward one on adj(H) P2 = v0 (h2 × h3) +
// v1 (h3 × h1) + v2 (h1 × h2) (h_i the rows of H, v = P2), linear in each row:
//   ∂/∂h1 = v1 [h3]× − v2 [h2]×,  ∂/∂h2 = v2 [h1]× − v0 [h3]×,  ∂/∂h3 = v0 [h2]× − v1 [h1]×.
inline bool h_residuals_jacobian(const Eigen::Matrix3d& H, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                                 const Eigen::Vector2d& x2, double s1, double s2, double* r, double* J_H,
                                 double* J_l1, double* J_l2) {
  namespace d = pixel_error_detail;
  const Eigen::Matrix3d A = adjugate(H);  // columns h2 × h3, h3 × h1, h1 × h2
  const Eigen::Vector3d h1 = H.row(0), h2 = H.row(1), h3 = H.row(2);
  d::TransferJacobian f, b;
  if (!d::transfer_jacobian(H, x1, lambda1, lambda2, &f) || !d::transfer_jacobian(A, x2, lambda2, lambda1, &b))
    return false;
  r[0] = s2 * (f.y.x() - x2.x());
  r[1] = s2 * (f.y.y() - x2.y());
  r[2] = s1 * (b.y.x() - x1.x());
  r[3] = s1 * (b.y.y() - x1.y());
  const Eigen::Vector3d& v = b.P;
  const Eigen::Matrix3d dq_dh[3] = {v.y() * skew(h3) - v.z() * skew(h2), v.z() * skew(h1) - v.x() * skew(h3),
                                    v.x() * skew(h2) - v.y() * skew(h1)};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix<double, 2, 3> back = b.dy_dq * dq_dh[i];  // by the row h_i
    for (int j = 0; j < 3; ++j) {
      const int c = 3 * i + j;
      J_H[0 * 9 + c] = s2 * f.dy_dq(0, i) * f.P(j);
      J_H[1 * 9 + c] = s2 * f.dy_dq(1, i) * f.P(j);
      J_H[2 * 9 + c] = s1 * back(0, j);
      J_H[3 * 9 + c] = s1 * back(1, j);
    }
  }
  J_l1[0] = s2 * f.dy_dlambda_from.x();
  J_l1[1] = s2 * f.dy_dlambda_from.y();
  J_l1[2] = s1 * b.dy_dlambda_to.x();
  J_l1[3] = s1 * b.dy_dlambda_to.y();
  J_l2[0] = s2 * f.dy_dlambda_to.x();
  J_l2[1] = s2 * f.dy_dlambda_to.y();
  J_l2[2] = s1 * b.dy_dlambda_from.x();
  J_l2[3] = s1 * b.dy_dlambda_from.y();
  return true;
}

// The squared distances compared with threshold² (see above); +inf where undefined.
// The same F distance as f_residuals, in closed form for the RANSAC hot loop: with the lifted
// points q_i = (x_i, d_i), d_i = 1 + λ_i|x_i|², a = F q1, b = Fᵀ q2, E = q2·a (so e = E/(d1 d2))
// and u1 = d1 b' − 2λ1 x1 (x1·b'), u2 = d2 a' − 2λ2 x2 (x2·a') (primes: first two entries),
//   dist² = E² / (|u1|²/(d1 s1)² + |u2|²/(d2 s2)²).
inline double f_distance2(const Eigen::Matrix3d& F, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                          const Eigen::Vector2d& x2, double s1, double s2) {
  const double r1 = x1.squaredNorm(), r2 = x2.squaredNorm();
  const double d1 = 1.0 + lambda1 * r1, d2 = 1.0 + lambda2 * r2;
  if (!(d1 > 0.0) || !(d2 > 0.0) || lambda1 * r1 > 1.0 || lambda2 * r2 > 1.0)
    return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d q1(x1.x(), x1.y(), d1), q2(x2.x(), x2.y(), d2);
  const Eigen::Vector3d a = F * q1, b = F.transpose() * q2;
  const double E = q2.dot(a);
  const double xb = x1.x() * b.x() + x1.y() * b.y(), xa = x2.x() * a.x() + x2.y() * a.y();
  const double u1x = d1 * b.x() - 2.0 * lambda1 * x1.x() * xb, u1y = d1 * b.y() - 2.0 * lambda1 * x1.y() * xb;
  const double u2x = d2 * a.x() - 2.0 * lambda2 * x2.x() * xa, u2y = d2 * a.y() - 2.0 * lambda2 * x2.y() * xa;
  const double k1 = d1 * s1, k2 = d2 * s2;
  const double g = (u1x * u1x + u1y * u1y) / (k1 * k1) + (u2x * u2x + u2y * u2y) / (k2 * k2);
  if (!(g > 1e-300)) return std::numeric_limits<double>::infinity();
  return E * E / g;
}

namespace pixel_error_detail {

// The transfer x → undistort(λ_from) → M → distort(λ_to) in normalised coordinates, y = T(x),
// with what its Jacobian needs (pixel_jacobian).
struct ForwardTransfer {
  double d = 1.0, w = 1.0, c = 1.0;  // 1 + λ_from|x|², √(1 − 4 λ_to |u|²), 2/(1 + w)
  Eigen::Vector3d q;                  // M (p, 1)
  Eigen::Vector2d u, y;               // q's projection, and y = c u
};

// False outside the model's domain.
inline bool forward_transfer(const Eigen::Matrix3d& M, double lambda_from, double lambda_to, const Eigen::Vector2d& x,
                             ForwardTransfer* t) {
  const double r = x.squaredNorm();
  t->d = 1.0 + lambda_from * r;
  if (!(t->d > 0.0) || (lambda_from > 0.0 && lambda_from * r > 1.0)) return false;
  t->q = M * Eigen::Vector3d(x.x() / t->d, x.y() / t->d, 1.0);
  const Eigen::Vector3d& q = t->q;
  if (!(std::abs(q.z()) > 1e-12 * (std::abs(q.x()) + std::abs(q.y())))) return false;
  t->u = Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
  const double disc = 1.0 - 4.0 * lambda_to * t->u.squaredNorm();
  if (!(disc > 0.0)) return false;
  t->w = std::sqrt(disc);
  t->c = 2.0 / (1.0 + t->w);
  t->y = t->c * t->u;
  return true;
}

// J = ∂(s_to T)/∂(s_from x), the transfer's Jacobian in pixels at x (transfer_jacobian's
// factors with respect to x, p = x/(1 + λ_from|x|²)).
inline Eigen::Matrix2d pixel_jacobian(const ForwardTransfer& t, const Eigen::Matrix3d& M, double lambda_from,
                                      double lambda_to, const Eigen::Vector2d& x, double s_from, double s_to) {
  const double k = 1.0 / (t.w * (1.0 + t.w) * (1.0 + t.w));
  const Eigen::Matrix2d dy_du = t.c * Eigen::Matrix2d::Identity() + t.u * (8.0 * lambda_to * k * t.u).transpose();
  Eigen::Matrix<double, 2, 3> du_dq;
  du_dq << 1.0 / t.q.z(), 0.0, -t.u.x() / t.q.z(), 0.0, 1.0 / t.q.z(), -t.u.y() / t.q.z();
  const Eigen::Matrix2d dp_dx =
      (t.d * Eigen::Matrix2d::Identity() - 2.0 * lambda_from * x * x.transpose()) / (t.d * t.d);
  return (s_to / s_from) * (dy_du * (du_dq * M.leftCols<2>()) * dp_dx);
}

}  // namespace pixel_error_detail

// ½ of the four residuals' squares (h_residuals): the symmetric transfer distance², in pixels.
inline double h_transfer_distance2(const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hinv, double lambda1,
                                   double lambda2, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1,
                                   double s2) {
  namespace d = pixel_error_detail;
  d::ForwardTransfer forward, backward;
  if (!d::forward_transfer(H, lambda1, lambda2, x1, &forward) ||
      !d::forward_transfer(Hinv, lambda2, lambda1, x2, &backward))
    return std::numeric_limits<double>::infinity();
  return 0.5 * ((s2 * s2) * (forward.y - x2).squaredNorm() + (s1 * s1) * (backward.y - x1).squaredNorm());
}

// The largest local magnification of the transfer, σ_max(J), at which h_distance2 trusts its
// first-order geometric error; beyond it, the symmetric transfer distance.
inline constexpr double kGeometricMaxScale = 8.0;

namespace pixel_error_detail {

// h_distance2 from the forward transfer of x1.
inline double h_distance2_from(const ForwardTransfer& t, const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hinv,
                               double lambda1, double lambda2, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                               double s1, double s2) {
  const double r2 = x2.squaredNorm();  // x2 within its own image's domain
  if (!(1.0 + lambda2 * r2 > 0.0) || (lambda2 > 0.0 && lambda2 * r2 > 1.0)) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d J = pixel_jacobian(t, H, lambda1, lambda2, x1, s1, s2);
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity() + J * J.transpose();  // det ≥ 1
  if (!(A.trace() - 2.0 <= 2.0 * kGeometricMaxScale * kGeometricMaxScale))
    return h_transfer_distance2(H, Hinv, lambda1, lambda2, x1, x2, s1, s2);
  const Eigen::Vector2d e = s2 * (t.y - x2);
  return 2.0 * (A(1, 1) * e.x() * e.x() - 2.0 * A(0, 1) * e.x() * e.y() + A(0, 0) * e.y() * e.y()) / A.determinant();
}

}  // namespace pixel_error_detail

// The H inlier distance², in pixels: the first-order geometric (reprojection) error of Hartley
// & Zisserman §4.2.6 (Sampson's for H), through the distortion. With e = s2 (T(x1) − x2) the
// transfer error and J the transfer's local Jacobian in pixels, the smallest total move of the
// two points that makes them consistent is, to first order, eᵀ (I + J Jᵀ)⁻¹ e; doubled, so that
// near the identity (J = I) it is |e|², the ½(|forward|² + |backward|²) of h_residuals that
// radmatch's H thresholds were set by. Where the transfer magnifies or shrinks (a zoom, strong
// perspective, the edge of a strongly distorted image) the transfer errors grow with the
// magnification and this does not: with 1 px of noise per coordinate in each image the
// symmetric transfer distance is 2.0 px RMS without a zoom and 6.2 px at a 6× zoom, this
// 2.0 px at both. Near the line that H sends to infinity the magnification has no bound and
// the linearisation would call any point consistent (random points in a 100-pixel image: one
// at a magnification of 9·10⁴ passed at 0.5 px): where J's squared singular values sum to
// more than 2 kGeometricMaxScale², the symmetric transfer distance (h_transfer_distance2)
// judges. (The refinement minimises h_residuals weighted by h_geometric_weight; this is the
// test of which points are consistent.) Infinite outside the model's domain.
inline double h_distance2(const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hinv, double lambda1, double lambda2,
                          const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2) {
  namespace d = pixel_error_detail;
  d::ForwardTransfer t;
  if (!d::forward_transfer(H, lambda1, lambda2, x1, &t)) return std::numeric_limits<double>::infinity();
  return d::h_distance2_from(t, H, Hinv, lambda1, lambda2, x1, x2, s1, s2);
}

// h_distance2 where it is below `bound`; where it is not, some value ≥ bound (RANSAC's inlier
// test and truncated score need no more, and most points of most hypotheses are outliers). The
// forward transfer error e alone bounds h_distance2 from below by |e|²/(1 + kGeometricMaxScale²):
// the geometric error is at least 2|e|²/λ_max(I + J Jᵀ), and λ_max ≤ 1 + 2 kGeometricMaxScale²
// where it judges; the transfer distance, where it does, at least ½|e|². Past the bound that is
// returned, without J or the backward transfer.
inline double h_distance2_below(const Eigen::Matrix3d& H, const Eigen::Matrix3d& Hinv, double lambda1, double lambda2,
                                const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2,
                                double bound) {
  namespace d = pixel_error_detail;
  d::ForwardTransfer t;
  if (!d::forward_transfer(H, lambda1, lambda2, x1, &t)) return std::numeric_limits<double>::infinity();
  const double lower = (s2 * s2) * (t.y - x2).squaredNorm() / (1.0 + kGeometricMaxScale * kGeometricMaxScale);
  if (lower >= bound) return lower;
  return d::h_distance2_from(t, H, Hinv, lambda1, lambda2, x1, x2, s1, s2);
}

// The weight that makes h_residuals' squares, ½(|forward|² + |backward|²), the geometric
// distance² of h_distance2 where the transfer's local scale is z (J ≈ z R, z² = |det J|):
// 2 z / (1 + z²), 1 at z = 1, 0.32 at a 6× zoom. The refinement weighs each correspondence's
// residuals by it, taken at its starting model, so that it minimises what the inlier test
// measures. 1 where the transfer is undefined.
inline double h_geometric_weight(const Eigen::Matrix3d& H, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                                 double s1, double s2) {
  namespace d = pixel_error_detail;
  d::ForwardTransfer t;
  if (!d::forward_transfer(H, lambda1, lambda2, x1, &t)) return 1.0;
  const double z2 = std::abs(d::pixel_jacobian(t, H, lambda1, lambda2, x1, s1, s2).determinant());
  if (!(z2 > 0.0) || !std::isfinite(z2)) return 1.0;
  return 2.0 * std::sqrt(z2) / (1.0 + z2);
}

}  // namespace radmatch
