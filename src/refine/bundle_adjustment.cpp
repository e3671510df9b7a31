#include "refine/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <memory>

namespace radmatch {

namespace {

// The reprojection residual of one observation, in pixels (bundle_adjustment.h).
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& x_n, double scale) : x(x_n), s(scale) {}

  template <typename T>
  bool operator()(const T* lambda, const T* focal, const T* centre, const T* rotation, const T* translation,
                  const T* point, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(rotation, point, p);
    for (int i = 0; i < 3; ++i) p[i] += translation[i];
    // Behind the camera, or beyond the image circle of a pincushion λ: the nearest valid value
    // keeps the residual finite and continuous (the robust loss caps its weight).
    const T z = p[2] > T(1e-6) ? p[2] : T(1e-6);
    const T u = focal[0] * p[0] / z, v = focal[0] * p[1] / z;
    T disc = T(1.0) - T(4.0) * lambda[0] * (u * u + v * v);
    if (disc < T(1e-9)) disc = T(1e-9);
    const T k = T(2.0) / (T(1.0) + ceres::sqrt(disc));
    residual[0] = T(s) * (k * u + centre[0] - T(x.x()));
    residual[1] = T(s) * (k * v + centre[1] - T(x.y()));
    return true;
  }

  Eigen::Vector2d x;
  double s;
};

// The centre's prior: δ ~ N(0, σ²) per axis, as a residual in its own units.
struct CentrePrior {
  explicit CentrePrior(double sigma) : inv(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* centre, T* residual) const {
    residual[0] = centre[0] * T(inv);
    residual[1] = centre[1] * T(inv);
    return true;
  }
  double inv;
};

// The covariance of the intrinsics blocks (in their order, each at its tangent size), unscaled:
// the inverse of the Schur complement of the points in JᵀJ of the robustified Jacobian. Each
// point's 3×3 block is inverted within its own range (a point near the direction of motion has a
// depth no view fixes; its null direction carries no information about the cameras), so one
// such point does not make the whole problem look rank-deficient, as it does to a sparse QR of
// the full Jacobian (Ceres's Covariance), whose tolerance is relative to the largest column.
// None when the cameras and intrinsics themselves are not fixed (a camera that never moved).
std::optional<Eigen::MatrixXd> intrinsics_covariance(ceres::Problem& problem, const std::vector<double*>& intrinsics,
                                                     BundleState& st, const std::vector<BundleObservation>& obs) {
  // Columns: the intrinsics, then the variable pose blocks, then the points.
  std::vector<double*> blocks = intrinsics;
  int nc = 0;
  for (double* b : intrinsics) nc += problem.ParameterBlockTangentSize(b);
  const int n_intrinsics = nc;
  std::vector<int> rot_col(st.poses.size(), -1), tr_col(st.poses.size(), -1);
  for (size_t v = 0; v < st.poses.size(); ++v) {
    double* r = st.poses[v].rotation.data();
    double* t = st.poses[v].translation.data();
    if (!problem.HasParameterBlock(r)) continue;
    if (!problem.IsParameterBlockConstant(r)) {
      blocks.push_back(r);
      rot_col[v] = nc;
      nc += 3;
    }
    if (!problem.IsParameterBlockConstant(t)) {
      blocks.push_back(t);
      tr_col[v] = nc;
      nc += problem.ParameterBlockTangentSize(t);
    }
  }
  // Points: 3 columns, or 2 for directions on the sphere (rotation only); slot k starts at
  // slot_col[k].
  std::vector<int> point_col(st.points.size(), -1), slot_col, slot_size;
  int n_cols = nc;
  for (const auto& o : obs)
    if (point_col[o.point] < 0) {
      double* X = st.points[o.point].data();
      point_col[o.point] = n_cols;
      slot_col.push_back(n_cols);
      slot_size.push_back(problem.ParameterBlockTangentSize(X));
      n_cols += slot_size.back();
      blocks.push_back(X);
    }
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = blocks;
  eval.apply_loss_function = true;
  ceres::CRSMatrix J;
  if (!problem.Evaluate(eval, nullptr, nullptr, nullptr, &J) || J.num_cols != n_cols) return std::nullopt;

  // Rows of each point (its observations' two residuals); the rest (the centre's prior) touch
  // the intrinsics alone.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(nc, nc);
  std::vector<std::vector<int>> rows_of(st.points.size());
  for (int row = 0; row < J.num_rows; ++row) {
    int point = -1;
    for (int k = J.rows[row]; k < J.rows[row + 1]; ++k)
      if (J.cols[k] >= nc) point = J.cols[k];
    if (point < 0) {
      for (int a = J.rows[row]; a < J.rows[row + 1]; ++a)
        for (int b = J.rows[row]; b < J.rows[row + 1]; ++b) S(J.cols[a], J.cols[b]) += J.values[a] * J.values[b];
    } else {
      const int slot = static_cast<int>(std::upper_bound(slot_col.begin(), slot_col.end(), point) - slot_col.begin()) - 1;
      rows_of[slot].push_back(row);
    }
  }
  std::vector<int> cols;
  for (size_t slot = 0; slot < slot_col.size(); ++slot) {
    const auto& rows = rows_of[slot];
    if (rows.empty()) continue;
    const int ps = slot_size[slot];
    cols.clear();
    for (int row : rows)
      for (int k = J.rows[row]; k < J.rows[row + 1]; ++k)
        if (J.cols[k] < nc && std::find(cols.begin(), cols.end(), J.cols[k]) == cols.end()) cols.push_back(J.cols[k]);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows.size(), cols.size());
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(rows.size(), ps);
    for (size_t i = 0; i < rows.size(); ++i)
      for (int k = J.rows[rows[i]]; k < J.rows[rows[i] + 1]; ++k) {
        if (J.cols[k] >= nc) {
          B(i, J.cols[k] - slot_col[slot]) = J.values[k];
        } else {
          A(i, std::find(cols.begin(), cols.end(), J.cols[k]) - cols.begin()) = J.values[k];
        }
      }
    const Eigen::MatrixXd Hpp = B.transpose() * B;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hpp);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(ps);
    for (int k = 0; k < ps; ++k)
      if (eig.eigenvalues()[k] > 1e-6 * eig.eigenvalues()[ps - 1]) inv[k] = 1.0 / eig.eigenvalues()[k];
    const Eigen::MatrixXd Hpp_pinv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    const Eigen::MatrixXd Hcp = A.transpose() * B;
    const Eigen::MatrixXd local = A.transpose() * A - Hcp * Hpp_pinv * Hcp.transpose();
    for (size_t a = 0; a < cols.size(); ++a)
      for (size_t b = 0; b < cols.size(); ++b) S(cols[a], cols[b]) += local(a, b);
  }
  // Scaled to unit diagonal, so that the rank test does not depend on the parameters' units.
  const Eigen::VectorXd d = S.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Sn = d.asDiagonal() * S * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Sn);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()[0] > 1e-12 * eig.eigenvalues()[nc - 1])) return std::nullopt;
  const Eigen::MatrixXd inv_n =
      eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::MatrixXd cov = d.asDiagonal() * inv_n * d.asDiagonal();
  if (!cov.allFinite()) return std::nullopt;
  return cov.topLeftCorner(n_intrinsics, n_intrinsics);
}

}  // namespace

bool project_division(const Eigen::Vector3d& p, double lambda, double focal, const Eigen::Vector2d& centre,
                      Eigen::Vector2d* x_n) {
  if (p.z() <= 1e-9) return false;
  const Eigen::Vector2d u = focal * p.head<2>() / p.z();
  const double disc = 1.0 - 4.0 * lambda * u.squaredNorm();
  if (disc <= 0.0) return false;
  *x_n = 2.0 / (1.0 + std::sqrt(disc)) * u + centre;
  return true;
}

BundleResult bundle_adjust(const std::vector<BundleObservation>& observations, const BundleState& start,
                           const BundleOptions& options) {
  BundleResult out;
  out.state = start;
  BundleState& st = out.state;
  const int n_views = static_cast<int>(st.poses.size());

  // One loss object for all residuals, owned here: Ceres must not delete it once per block.
  std::unique_ptr<ceres::LossFunction> loss_owner(options.loss_px > 0 ? new ceres::HuberLoss(options.loss_px) : nullptr);
  ceres::LossFunction* loss = loss_owner.get();
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);

  std::vector<ceres::ResidualBlockId> blocks;
  blocks.reserve(observations.size());
  for (const auto& o : observations) {
    auto* cost = new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 1, 1, 2, 3, 3, 3>(
        new ReprojectionCost(o.x_n, options.scale_px));
    blocks.push_back(problem.AddResidualBlock(cost, loss, &st.lambda, &st.focal, st.centre.data(),
                                              st.poses[o.view].rotation.data(), st.poses[o.view].translation.data(),
                                              st.points[o.point].data()));
  }
  if (blocks.empty()) return out;
  const bool centre_prior = !options.fit_centre && options.centre_sigma > 0;
  if (centre_prior)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePrior, 2, 2>(new CentrePrior(options.centre_sigma)),
                             nullptr, st.centre.data());
  problem.SetParameterLowerBound(&st.lambda, 0, options.lambda_min);
  problem.SetParameterUpperBound(&st.lambda, 0, options.lambda_max);
  problem.SetParameterLowerBound(&st.focal, 0, options.focal_min);
  problem.SetParameterUpperBound(&st.focal, 0, options.focal_max);
  if (!options.fit_centre) problem.SetParameterBlockConstant(st.centre.data());
  if (!options.fit_focal) problem.SetParameterBlockConstant(&st.focal);
  if (!options.fit_lambda) problem.SetParameterBlockConstant(&st.lambda);
  if (options.rotation_only) {
    // Every camera at the origin, every point a direction (unit length, on the sphere).
    for (const auto& o : observations) {
      st.poses[o.view].translation.setZero();
      problem.SetParameterBlockConstant(st.poses[o.view].translation.data());
      if (!problem.HasManifold(st.points[o.point].data())) {
        st.points[o.point].normalize();
        problem.SetManifold(st.points[o.point].data(), new ceres::SphereManifold<3>());
      }
    }
    if (problem.HasParameterBlock(st.poses[options.fixed_view].rotation.data()))
      problem.SetParameterBlockConstant(st.poses[options.fixed_view].rotation.data());
  }
  for (int v = 0; v < n_views && !options.rotation_only; ++v) {
    if (!problem.HasParameterBlock(st.poses[v].rotation.data())) continue;
    if (v == options.fixed_view) {
      problem.SetParameterBlockConstant(st.poses[v].rotation.data());
      problem.SetParameterBlockConstant(st.poses[v].translation.data());
    } else if (v == options.scale_view) {
      problem.SetManifold(st.poses[v].translation.data(), new ceres::SphereManifold<3>());
    }
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.threads;
  solver.function_tolerance = 1e-7;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.usable = summary.IsSolutionUsable() && std::isfinite(st.lambda) && std::isfinite(st.focal);
  if (!out.usable) return out;

  // Residuals without the loss: their variance scales the covariance.
  ceres::Problem::EvaluateOptions eval;
  eval.residual_blocks = blocks;
  eval.apply_loss_function = false;
  std::vector<double> r;
  problem.Evaluate(eval, nullptr, &r, nullptr, nullptr);
  double sum2 = 0.0;
  out.residual_px.resize(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    out.residual_px[i] = std::hypot(r[2 * i], r[2 * i + 1]);
    // Huber's weight: an outlier's share of the variance is what the loss lets it have.
    const double a = out.residual_px[i];
    sum2 += (options.loss_px > 0 && a > options.loss_px) ? options.loss_px * (2 * a - options.loss_px) : a * a;
  }
  // The free parameters: the tangent sizes of the blocks not held (a direction on the sphere
  // has two, the scale view's translation two).
  int n_params = 0;
  std::vector<double*> parameter_blocks;
  problem.GetParameterBlocks(&parameter_blocks);
  for (double* block : parameter_blocks)
    if (!problem.IsParameterBlockConstant(block)) n_params += problem.ParameterBlockTangentSize(block);
  const double dof = std::max(1.0, static_cast<double>(r.size()) - n_params);
  out.residual_sigma_px = std::sqrt(sum2 / dof);
  if (!options.covariance) return out;

  // The centre as a nuisance: free, held by its prior, at the optimum of the held centre.
  if (centre_prior) problem.SetParameterBlockVariable(st.centre.data());
  const bool centre_free = options.fit_centre || centre_prior;
  std::vector<double*> intrinsics = {&st.lambda, &st.focal};
  if (centre_free) intrinsics.push_back(st.centre.data());
  const auto cov = intrinsics_covariance(problem, intrinsics, st, observations);
  if (!cov) {
    out.covariance_failure = "the views do not fix the camera: the joint covariance is rank-deficient";
    return out;
  }
  const Eigen::MatrixXd C = *cov * (out.residual_sigma_px * out.residual_sigma_px);
  out.lambda_sigma = std::sqrt(C(0, 0));
  out.focal_sigma = std::sqrt(C(1, 1));
  if (centre_free) {
    out.centre_sigma = Eigen::Vector2d(std::sqrt(C(2, 2)), std::sqrt(C(3, 3)));
    if (centre_prior) {
      // λ's σ with the centre held: the variance of λ given δ, Σ_λλ − Σ_λδ Σ_δδ⁻¹ Σ_δλ.
      const Eigen::Matrix2d cc = C.block<2, 2>(2, 2);
      const Eigen::Vector2d lc = C.block<1, 2>(0, 2).transpose();
      out.lambda_sigma_fit = std::sqrt(std::max(0.0, C(0, 0) - lc.dot(cc.ldlt().solve(lc))));
    }
  }
  return out;
}

}  // namespace radmatch
