#include "refine/refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "geometry/pixel_error.h"

namespace radmatch {
namespace {

// F = U diag(1, σ, 0) Vᵀ from unit quaternions u, v (Ceres order w, x, y, z) and σ.
template <typename T>
Eigen::Matrix<T, 3, 3> f_from_params(const T* u, const T* v, const T* sigma) {
  T Ur[9], Vr[9];
  ceres::QuaternionToRotation(u, Ur);  // row-major
  ceres::QuaternionToRotation(v, Vr);
  const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> U(Ur), V(Vr);
  return U.col(0) * V.col(0).transpose() + sigma[0] * U.col(1) * V.col(1).transpose();
}

// The adjugate: H⁻¹ up to scale, which is all a transfer needs, and smooth for autodiff.
template <typename T>
Eigen::Matrix<T, 3, 3> adjugate(const Eigen::Matrix<T, 3, 3>& H) {
  Eigen::Matrix<T, 3, 3> A;
  A(0, 0) = H(1, 1) * H(2, 2) - H(1, 2) * H(2, 1);
  A(0, 1) = H(0, 2) * H(2, 1) - H(0, 1) * H(2, 2);
  A(0, 2) = H(0, 1) * H(1, 2) - H(0, 2) * H(1, 1);
  A(1, 0) = H(1, 2) * H(2, 0) - H(1, 0) * H(2, 2);
  A(1, 1) = H(0, 0) * H(2, 2) - H(0, 2) * H(2, 0);
  A(1, 2) = H(0, 2) * H(1, 0) - H(0, 0) * H(1, 2);
  A(2, 0) = H(1, 0) * H(2, 1) - H(1, 1) * H(2, 0);
  A(2, 1) = H(0, 1) * H(2, 0) - H(0, 0) * H(2, 1);
  A(2, 2) = H(0, 0) * H(1, 1) - H(0, 1) * H(1, 0);
  return A;
}

// λ block of size K: K = 1 is shared (λ1 = λ2) or none (held constant at 0), K = 2 separate.
template <int K>
struct FCost {
  Eigen::Vector2d x1, x2;
  double s1, s2;
  template <typename T>
  bool operator()(const T* u, const T* v, const T* sigma, const T* lambda, T* r) const {
    const Eigen::Matrix<T, 3, 3> F = f_from_params(u, v, sigma);
    const T l2 = K == 2 ? lambda[1] : lambda[0];
    if (f_residuals(F, lambda[0], l2, x1, x2, s1, s2, r)) return true;
    for (int i = 0; i < 4; ++i) r[i] = T(0.0);  // outside the domain: contributes nothing
    return true;
  }
};

template <int K>
struct HCost {
  Eigen::Vector2d x1, x2;
  double s1, s2;
  template <typename T>
  bool operator()(const T* h, const T* lambda, T* r) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> H(h);
    const Eigen::Matrix<T, 3, 3> Hm = H;
    const T l2 = K == 2 ? lambda[1] : lambda[0];
    if (h_residuals(Hm, adjugate(Hm), lambda[0], l2, x1, x2, s1, s2, r)) return true;
    for (int i = 0; i < 4; ++i) r[i] = T(0.0);
    return true;
  }
};

// Orthonormal representation of a rank-2 F: rotations with det +1 and σ = σ2/σ1 ∈ [0, 1].
void f_to_params(const Eigen::Matrix3d& F, double* u, double* v, double* sigma) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U.col(2) *= -1.0;  // the third columns multiply σ3 = 0
  if (V.determinant() < 0) V.col(2) *= -1.0;
  ceres::RotationMatrixToQuaternion(U.data(), u);  // Ceres reads these column-major
  ceres::RotationMatrixToQuaternion(V.data(), v);
  const Eigen::Vector3d s = svd.singularValues();
  *sigma = s(0) > 0 ? s(1) / s(0) : 0.0;
}

}  // namespace

TwoViewModel refine_model(const TwoViewModel& model, const TwoViewData& data, std::span<const int> indices,
                          const RefineOptions& opt, RefineSummary* summary) {
  RefineSummary local;
  RefineSummary& sum = summary ? *summary : local;
  sum = RefineSummary{};
  if (indices.empty() || !model.M.allFinite()) return model;

  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  std::unique_ptr<ceres::LossFunction> loss;
  if (opt.loss_scale_px > 0) loss = std::make_unique<ceres::HuberLoss>(opt.loss_scale_px);

  const bool separate = opt.distortion == DistortionMode::Separate;
  double lambda[2] = {model.lambda1, model.lambda2};
  if (opt.distortion == DistortionMode::None) lambda[0] = lambda[1] = 0.0;
  if (opt.distortion == DistortionMode::Shared) lambda[0] = 0.5 * (model.lambda1 + model.lambda2);

  double u[4], v[4], sigma = 0.0;
  double h[9];
  if (opt.kind == ModelKind::F) {
    f_to_params(model.M, u, v, &sigma);
    for (int i : indices) {
      const FCost<1> c1{data.x1[i], data.x2[i], data.s1, data.s2};
      ceres::CostFunction* cost =
          separate ? static_cast<ceres::CostFunction*>(
                         new ceres::AutoDiffCostFunction<FCost<2>, 4, 4, 4, 1, 2>(new FCost<2>{c1.x1, c1.x2, c1.s1, c1.s2}))
                   : new ceres::AutoDiffCostFunction<FCost<1>, 4, 4, 4, 1, 1>(new FCost<1>(c1));
      problem.AddResidualBlock(cost, loss.get(), u, v, &sigma, lambda);
    }
    problem.SetManifold(u, new ceres::QuaternionManifold);
    problem.SetManifold(v, new ceres::QuaternionManifold);
  } else {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Hr = model.M / model.M.norm();
    std::copy(Hr.data(), Hr.data() + 9, h);
    for (int i : indices) {
      const HCost<1> c1{data.x1[i], data.x2[i], data.s1, data.s2};
      ceres::CostFunction* cost =
          separate ? static_cast<ceres::CostFunction*>(
                         new ceres::AutoDiffCostFunction<HCost<2>, 4, 9, 2>(new HCost<2>{c1.x1, c1.x2, c1.s1, c1.s2}))
                   : new ceres::AutoDiffCostFunction<HCost<1>, 4, 9, 1>(new HCost<1>(c1));
      problem.AddResidualBlock(cost, loss.get(), h, lambda);
    }
    problem.SetManifold(h, new ceres::SphereManifold<9>);
  }
  // No bounds on λ (or σ, which may change sign freely): bounds make Ceres project every
  // step with a line search, a third of the time here. A result outside the plausible λ range
  // is refused below instead.
  if (opt.distortion == DistortionMode::None) problem.SetParameterBlockConstant(lambda);

  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 10 or fewer parameters: JᵀJ is tiny
  sopt.max_num_iterations = opt.max_iterations;
  sopt.num_threads = 1;
  sopt.logging_type = ceres::SILENT;
  sopt.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary s;
  ceres::Solve(sopt, &problem, &s);
  sum.initial_cost = s.initial_cost;
  sum.final_cost = s.final_cost;
  sum.iterations = static_cast<int>(s.iterations.size());

  TwoViewModel out = model;
  if (opt.kind == ModelKind::F) {
    out.M = f_from_params(u, v, &sigma);
  } else {
    out.M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(h);
  }
  out.lambda1 = lambda[0];
  out.lambda2 = separate ? lambda[1] : lambda[0];
  const double norm = out.M.norm();
  if (!s.IsSolutionUsable() || !out.M.allFinite() || !(norm > 0) || !opt.lambda_range.contains(out))
    return model;
  out.M /= norm;
  sum.usable = true;
  if (opt.lambda_sigma && opt.distortion != DistortionMode::None) {
    // Parameters on their manifolds: F 3 + 3 + 1, H 8, plus the λ's.
    const int params = (opt.kind == ModelKind::F ? 7 : 8) + (separate ? 2 : 1);
    const int residuals = 4 * static_cast<int>(indices.size());
    const double inf = std::numeric_limits<double>::infinity();
    Eigen::Vector2d sigma_l(inf, inf);
    if (residuals > params) {
      const double variance = 2.0 * s.final_cost / (residuals - params);
      // Ceres logs a covariance it cannot compute as an ERROR line on stderr (through glog);
      // here that is an answer, not an error of the user's run. Set once, before the first.
      static const bool quiet = [] {
        FLAGS_minloglevel = std::max<int>(FLAGS_minloglevel, google::GLOG_FATAL);
        return true;
      }();
      (void)quiet;
      ceres::Covariance::Options copt;
      // A JᵀJ too badly conditioned to invert (Compute fails) is an answer here: λ is not
      // determined, σ stays infinite.
      copt.algorithm_type = ceres::DENSE_SVD;
      copt.min_reciprocal_condition_number = 1e-14;
      ceres::Covariance covariance(copt);
      double c[4] = {inf, 0.0, 0.0, inf};
      const std::vector<std::pair<const double*, const double*>> blocks = {{lambda, lambda}};
      if (covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(lambda, lambda, c)) {
        const int k = separate ? 2 : 1;
        for (int j = 0; j < k; ++j) sigma_l[j] = std::sqrt(std::max(0.0, c[j * k + j] * variance));
        if (!separate) sigma_l[1] = sigma_l[0];
        for (int j = 0; j < 2; ++j)
          if (!std::isfinite(sigma_l[j])) sigma_l[j] = inf;
      }
    }
    sum.lambda_sigma = sigma_l;
  }
  return out;
}

}  // namespace radmatch
