#include "refine/pooled_refinement.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "geometry/matrix3.h"
#include "refine/two_view_costs.h"

namespace radmatch {
using namespace refine_detail;

namespace {

// A pair's model block (row-major, on its manifold) and the correspondences it explains.
struct Block {
  const PooledPair* pair = nullptr;
  double m[9];
};

}  // namespace

PooledRefinement refine_pooled(std::span<const PooledPair> pairs, double lambda0, const PooledRefineOptions& o) {
  PooledRefinement out;
  out.lambda = lambda0;
  for (const PooledPair& p : pairs) out.models.push_back(p.M);
  if (!std::isfinite(lambda0)) return out;

  std::vector<Block> blocks;
  std::vector<size_t> block_of;  // index in `pairs` of each block
  for (size_t i = 0; i < pairs.size(); ++i) {
    const PooledPair& p = pairs[i];
    if (p.data.size() == 0 || !p.M.allFinite() || (p.plane_to_image && p.kind != ModelKind::H)) continue;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> M;
    if (p.kind == ModelKind::F) {
      const auto unit = unit_rank_two(p.M);  // exactly rank 2, as the manifold needs
      if (!unit) continue;
      M = *unit;
    } else {
      if (!(p.M.norm() > 0)) continue;
      M = p.M / p.M.norm();
    }
    Block b;
    b.pair = &p;
    std::copy(M.data(), M.data() + 9, b.m);
    blocks.push_back(b);
    block_of.push_back(i);
  }
  if (blocks.empty()) return out;

  // Ceres logs a Jacobian it cannot evaluate as an ERROR line through glog; quiet, as refine.cpp.
  static const bool quiet = [] {
    FLAGS_minloglevel = std::max<int>(FLAGS_minloglevel, google::GLOG_FATAL);
    return true;
  }();
  (void)quiet;

  double lambda = lambda0;
  ceres::HuberLoss loss(o.loss_scale_px);  // one for every residual block, not owned by the problem
  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);  // owns the cost functions and the manifolds
  int params = 1, dof = 0;
  for (Block& b : blocks) {
    const TwoViewData& d = b.pair->data;
    for (int q = 0; q < d.size(); ++q) {
      ceres::CostFunction* cost;
      if (b.pair->kind == ModelKind::F) cost = new FCost<1>(d.x1[q], d.x2[q], d.s1, d.s2);
      else if (b.pair->plane_to_image) cost = new PlaneCost(d.x1[q], d.x2[q], d.s1, d.s2);
      else cost = new HCost<1>(d.x1[q], d.x2[q], d.s1, d.s2);
      problem.AddResidualBlock(cost, &loss, b.m, &lambda);
    }
    if (b.pair->kind == ModelKind::F) {
      problem.SetManifold(b.m, new RankTwoManifold());
      params += 7;
      dof += d.size();
    } else {
      problem.SetManifold(b.m, new ceres::SphereManifold<9>());
      params += 8;
      dof += 2 * d.size();
    }
    out.correspondences += d.size();
  }

  ceres::Solver::Options sopt;
  // The pairs' blocks are independent given λ: eliminate them (Schur) and solve for λ.
  sopt.linear_solver_type = ceres::DENSE_SCHUR;
  sopt.max_num_iterations = o.max_iterations;
  sopt.num_threads = 1;
  sopt.logging_type = ceres::SILENT;
  sopt.minimizer_progress_to_stdout = false;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (Block& b : blocks) ordering->AddElementToGroup(b.m, 0);
  ordering->AddElementToGroup(&lambda, 1);
  sopt.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary s;
  ceres::Solve(sopt, &problem, &s);
  out.iterations = static_cast<int>(s.iterations.size());
  if (!s.IsSolutionUsable() || !std::isfinite(lambda) || !o.lambda_range.contains(lambda)) return out;
  for (size_t j = 0; j < blocks.size(); ++j) {
    Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(blocks[j].m);
    if (!M.allFinite() || !(M.norm() > 0)) return out;
    out.models[block_of[j]] = M / M.norm();
  }
  out.lambda = lambda;
  out.final_cost = s.final_cost;
  out.usable = true;

  // The RMS of the plain (not robustified) residuals at the result.
  {
    ceres::Problem::EvaluateOptions eo;
    eo.apply_loss_function = false;
    std::vector<double> r;
    double cost = 0.0;
    problem.Evaluate(eo, &cost, &r, nullptr, nullptr);
    double sq = 0.0;
    for (double v : r) sq += v * v;
    out.rms_px = r.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(r.size()));
  }

  if (o.lambda_sigma) {
    const double inf = std::numeric_limits<double>::infinity();
    out.lambda_sigma = inf;
    if (dof > params) {
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::DENSE_SVD;  // a few hundred parameters at most
      co.min_reciprocal_condition_number = 1e-14;
      co.num_threads = 1;
      ceres::Covariance covariance(co);
      const std::vector<std::pair<const double*, const double*>> want = {{&lambda, &lambda}};
      double c = 0.0;
      if (covariance.Compute(want, &problem) && covariance.GetCovarianceBlock(&lambda, &lambda, &c)) {
        const double variance = 2.0 * s.final_cost / (dof - params);
        const double sigma = std::sqrt(std::max(0.0, c * variance));
        if (std::isfinite(sigma)) out.lambda_sigma = sigma;
      }
    }
  }
  return out;
}

}  // namespace radmatch
