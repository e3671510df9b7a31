// Internal to the refine layer (it includes Ceres, which only this layer links): the Ceres
// manifolds of the two-view matrices and the closed-form cost of one correspondence, shared by
// refine.cpp (one pair) and pooled_refinement.cpp (many pairs, one λ).
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>

#include "geometry/matrix3.h"
#include "geometry/pixel_error.h"

namespace radmatch::refine_detail {

// What the two matrix manifolds below share: a chart on the nine entries (row-major) of a
// rank-2 matrix M = U diag(s1, s2, 0) Vᵀ with U, V proper rotations, whose PlusJacobian the
// derived class gives (a Tangent-dimensional tangent); Minus to first order, δ = J⁺ (y − x)
// (Ceres's trust-region solver uses only Plus).
template <int Tangent>
class SvdChart : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 9; }
  int TangentSize() const override { return Tangent; }

  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Matrix<double, Tangent, 9> Jp;
    if (!pseudo_inverse(x, &Jp)) return false;
    const Eigen::Map<const Eigen::Matrix<double, 9, 1>> a(y), b(x);
    Eigen::Map<Eigen::Matrix<double, Tangent, 1>> out(y_minus_x);
    out = Jp * (a - b);
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Matrix<double, Tangent, 9> Jp;
    if (!pseudo_inverse(x, &Jp)) return false;
    Eigen::Map<Eigen::Matrix<double, Tangent, 9, Eigen::RowMajor>> out(jacobian);
    out = Jp;
    return true;
  }

 protected:
  using Jacobian = Eigen::Map<Eigen::Matrix<double, 9, Tangent, Eigen::RowMajor>>;
  // The SVD of x with U, V proper rotations (the third columns multiply s3 = 0).
  struct Frame {
    Eigen::Matrix3d U, V;
    double s1 = 0.0, s2 = 0.0;
    bool of(const double* x) {
      const Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x);
      if (!M.allFinite()) return false;
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
      U = svd.matrixU();
      V = svd.matrixV();
      if (U.determinant() < 0) U.col(2) *= -1.0;
      if (V.determinant() < 0) V.col(2) *= -1.0;
      s1 = svd.singularValues()(0);
      s2 = svd.singularValues()(1);
      return s1 > 0.0;
    }
  };
  static Eigen::Matrix3d rotation(const double* angle_axis) {
    Eigen::Matrix3d R;
    ceres::AngleAxisToRotationMatrix(angle_axis, ceres::ColumnMajorAdapter3x3(R.data()));
    return R;
  }
  static bool store(const Eigen::Matrix3d& y, double* x_plus_delta) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(x_plus_delta);
    out = y;
    return y.allFinite();
  }
  static void set_column(Jacobian& J, int c, const Eigen::Matrix3d& M) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) J(3 * i + j, c) = M(i, j);
  }

 private:
  bool pseudo_inverse(const double* x, Eigen::Matrix<double, Tangent, 9>* Jp) const {
    Eigen::Matrix<double, 9, Tangent, Eigen::RowMajor> J;
    if (!PlusJacobian(x, J.data())) return false;
    *Jp = (J.transpose() * J).ldlt().solve(J.transpose());
    return Jp->allFinite();
  }
};

// The rank-2 matrices F = U diag(s1, s2, 0) Vᵀ as a Ceres manifold on F's nine entries
// (row-major): the tangent is a rotation of U, one of V and a change of s2/s1,
//   F ⊞ δ = U R(δu) diag(s1, s2 + s1 δσ, 0) R(δv)ᵀ Vᵀ,   R(ω) = exp([ω]×),
// so the cost functions see F itself (no rotations built per residual) and rank 2 holds by
// construction. s1 stays fixed: F's scale is free and normalised at the end.
class RankTwoManifold final : public SvdChart<7> {
 public:
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Frame f;
    if (!f.of(x)) return false;
    const Eigen::Vector3d d(f.s1, f.s2 + f.s1 * delta[6], 0.0);
    return store(f.U * rotation(delta) * d.asDiagonal() * rotation(delta + 3).transpose() * f.V.transpose(),
                 x_plus_delta);
  }

  // d(F ⊞ δ)/dδ at δ = 0: U [e_k]× D Vᵀ, −U D [e_k]× Vᵀ (D = diag(s1, s2, 0)), s1 u2 v2ᵀ.
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Frame f;
    if (!f.of(x)) return false;
    Jacobian J(jacobian);
    const Eigen::Matrix3d D = Eigen::Vector3d(f.s1, f.s2, 0.0).asDiagonal();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d E = skew(Eigen::Vector3d::Unit(k));
      set_column(J, k, f.U * E * D * f.V.transpose());
      set_column(J, 3 + k, -(f.U * D * E * f.V.transpose()));
    }
    set_column(J, 6, f.s1 * f.U.col(1) * f.V.col(1).transpose());
    return J.allFinite();
  }
};

// The essential matrices E = s U diag(1, 1, 0) Vᵀ (U, V rotations, s > 0 the scale, fixed: the
// mean of the two singular values) as a Ceres manifold on E's nine entries (row-major), the
// tangent a rotation of U and one of V about its first two axes:
//   E ⊞ δ = s U R(δu) diag(1, 1, 0) R(δv)ᵀ Vᵀ,   δv = (δ3, δ4, 0),
// five dimensions: a rotation about the third axis applied to both U and V commutes with
// diag(1, 1, 0) and leaves E unchanged, so δv_z would only duplicate δu_z.
class EssentialManifold final : public SvdChart<5> {
 public:
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    Frame f;
    if (!f.of(x)) return false;
    const double dv[3] = {delta[3], delta[4], 0.0};
    return store(scale(f) * f.U * rotation(delta) * kD() * rotation(dv).transpose() * f.V.transpose(), x_plus_delta);
  }

  // d(E ⊞ δ)/dδ at δ = 0: s U [e_k]× D Vᵀ (k = 1, 2, 3), −s U D [e_k]× Vᵀ (k = 1, 2).
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Frame f;
    if (!f.of(x)) return false;
    Jacobian J(jacobian);
    const double s = scale(f);
    for (int k = 0; k < 3; ++k) set_column(J, k, s * f.U * skew(Eigen::Vector3d::Unit(k)) * kD() * f.V.transpose());
    for (int k = 0; k < 2; ++k)
      set_column(J, 3 + k, -(s * f.U * kD() * skew(Eigen::Vector3d::Unit(k)) * f.V.transpose()));
    return J.allFinite();
  }

 private:
  static Eigen::Matrix3d kD() { return Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal(); }
  static double scale(const Frame& f) { return 0.5 * (f.s1 + f.s2); }
};

// E projected onto the essential matrices: its two largest singular values replaced by their
// mean, the smallest by zero.
inline Eigen::Matrix3d nearest_essential(const Eigen::Matrix3d& E) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double m = 0.5 * (svd.singularValues()(0) + svd.singularValues()(1));
  return svd.matrixU() * Eigen::Vector3d(m, m, 0.0).asDiagonal() * svd.matrixV().transpose();
}


// The residuals' derivatives by the λ block from those by λ1 and λ2: K = 2 both (row-major
// 4 × 2), K = 1 their sum (one λ for both images, or none, held constant).
template <int K>
void lambda_jacobian(const double* J_l1, const double* J_l2, double* out) {
  for (int k = 0; k < 4; ++k) {
    if (K == 2) {
      out[2 * k] = J_l1[k];
      out[2 * k + 1] = J_l2[k];
    } else {
      out[k] = J_l1[k] + J_l2[k];
    }
  }
}

// The F or H residuals of one correspondence with their Jacobian in closed form
// (geometry/pixel_error.h: f_residuals_jacobian, h_residuals_jacobian with H⁻¹ taken as adj(H);
// each tested against automatic differentiation of the residuals). λ block of size K: K = 1 is
// shared (λ1 = λ2; ∂/∂λ = ∂/∂λ1 + ∂/∂λ2) or none (held constant), K = 2 separate.
// Without Jacobians (Ceres's trial steps, half of a refinement's evaluations) the residuals
// alone: the templated f_residuals / h_residuals, the same values without the Jacobian's work.
using ResidualsWithJacobian = bool (*)(const Eigen::Matrix3d&, double, double, const Eigen::Vector2d&,
                                       const Eigen::Vector2d&, double, double, double*, double*, double*, double*);
using ResidualsOnly = bool (*)(const Eigen::Matrix3d&, double, double, const Eigen::Vector2d&, const Eigen::Vector2d&,
                               double, double, double*);
inline bool f_residuals_only(const Eigen::Matrix3d& F, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                             const Eigen::Vector2d& x2, double s1, double s2, double* r) {
  return f_residuals<double>(F, lambda1, lambda2, x1, x2, s1, s2, r);
}
inline bool h_residuals_only(const Eigen::Matrix3d& H, double lambda1, double lambda2, const Eigen::Vector2d& x1,
                             const Eigen::Vector2d& x2, double s1, double s2, double* r) {
  return h_residuals<double>(H, adjugate(H), lambda1, lambda2, x1, x2, s1, s2, r);  // H⁻¹ as adj(H), as h_residuals_jacobian takes it
}
template <int K, ResidualsWithJacobian Residuals, ResidualsOnly Values>
class ClosedFormCost final : public ceres::SizedCostFunction<4, 9, K> {
 public:
  // weight: a constant factor on the residuals and their Jacobian (h_geometric_weight for H).
  ClosedFormCost(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2, double weight = 1.0)
      : x1_(x1), x2_(x2), s1_(s1), s2_(s2), weight_(weight) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(parameters[0]);
    const double* lambda = parameters[1];
    const bool want = jacobians && (jacobians[0] || jacobians[1]);
    if (!want) {
      if (!Values(M, lambda[0], K == 2 ? lambda[1] : lambda[0], x1_, x2_, s1_, s2_, residuals))
        std::fill(residuals, residuals + 4, 0.0);  // outside the domain: contributes nothing
      scale(residuals, 4);
      return true;
    }
    double JM[36], Jl1[4], Jl2[4];
    if (!Residuals(M, lambda[0], K == 2 ? lambda[1] : lambda[0], x1_, x2_, s1_, s2_, residuals, JM, Jl1, Jl2)) {
      std::fill(residuals, residuals + 4, 0.0);  // outside the domain: contributes nothing
      std::fill(JM, JM + 36, 0.0);
      std::fill(Jl1, Jl1 + 4, 0.0);
      std::fill(Jl2, Jl2 + 4, 0.0);
    }
    scale(residuals, 4);
    scale(JM, 36);
    scale(Jl1, 4);
    scale(Jl2, 4);
    if (jacobians[0]) std::copy(JM, JM + 36, jacobians[0]);
    if (jacobians[1]) lambda_jacobian<K>(Jl1, Jl2, jacobians[1]);
    return true;
  }

 private:
  void scale(double* v, int n) const {
    if (weight_ != 1.0)
      for (int i = 0; i < n; ++i) v[i] *= weight_;
  }
  Eigen::Vector2d x1_, x2_;
  double s1_, s2_;
  double weight_;
};
template <int K>
using FCost = ClosedFormCost<K, &f_residuals_jacobian, &f_residuals_only>;
template <int K>
using HCost = ClosedFormCost<K, &h_residuals_jacobian, &h_residuals_only>;

// H from a plane to an image: image 1 is the plane itself (a chessboard's grid, no lens), so its
// λ is 0 and only image 2's, the one λ block, moves: HCost's residuals at (0, λ), ∂/∂λ = ∂/∂λ2.
class PlaneCost final : public ceres::SizedCostFunction<4, 9, 1> {
 public:
  PlaneCost(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2)
      : x1_(x1), x2_(x2), s1_(s1), s2_(s2) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(parameters[0]);
    const double lambda = parameters[1][0];
    if (!(jacobians && (jacobians[0] || jacobians[1]))) {
      if (!h_residuals_only(M, 0.0, lambda, x1_, x2_, s1_, s2_, residuals)) std::fill(residuals, residuals + 4, 0.0);
      return true;
    }
    double JM[36], Jl1[4], Jl2[4];
    if (!h_residuals_jacobian(M, 0.0, lambda, x1_, x2_, s1_, s2_, residuals, JM, Jl1, Jl2)) {
      std::fill(residuals, residuals + 4, 0.0);  // outside the domain: contributes nothing
      std::fill(JM, JM + 36, 0.0);
      std::fill(Jl2, Jl2 + 4, 0.0);
    }
    if (jacobians[0]) std::copy(JM, JM + 36, jacobians[0]);
    if (jacobians[1]) std::copy(Jl2, Jl2 + 4, jacobians[1]);
    return true;
  }

 private:
  Eigen::Vector2d x1_, x2_;
  double s1_, s2_;
};

// The E family: the F residuals of F = K2⁻ᵀ E K1⁻¹, F_ij = E_ij k2_i k1_j with k = (1/f, 1/f, 1),
// so ∂r/∂E_ij = ∂r/∂F_ij k2_i k1_j.
template <int K>
class ECost final : public ceres::SizedCostFunction<4, 9, K> {
 public:
  ECost(const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double s1, double s2, const Eigen::Vector2d& focal)
      : f_(x1, x2, s1, s2), k1_(1.0 / focal.x(), 1.0 / focal.x(), 1.0), k2_(1.0 / focal.y(), 1.0 / focal.y(), 1.0) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    double F[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) F[3 * i + j] = parameters[0][3 * i + j] * k2_[i] * k1_[j];
    const double* p[2] = {F, parameters[1]};
    if (!f_.Evaluate(p, residuals, jacobians)) return false;
    if (jacobians && jacobians[0])
      for (int r = 0; r < 4; ++r)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) jacobians[0][9 * r + 3 * i + j] *= k2_[i] * k1_[j];
    return true;
  }

 private:
  FCost<K> f_;
  Eigen::Vector3d k1_, k2_;
};

}  // namespace radmatch::refine_detail
