#include "refine/refine.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "geometry/matrix3.h"
#include "refine/two_view_costs.h"

namespace radmatch {
using namespace refine_detail;

namespace {

// The residuals of all correspondences and their robustified Jacobian at the current
// parameters, evaluated from the cost functions directly (not through ceres::Problem::Evaluate,
// whose per-block bookkeeping cost as much as the cost functions themselves): rows four per
// correspondence in the order of the indices, columns the model block's tangent coordinates
// (Manifold::PlusJacobian), then λ's k. The loss weighs a correspondence as Ceres's corrector
// does (Triggs et al., "Bundle adjustment — a modern synthesis", 2000, §4.3): with ρ'' ≤ 0, as
// Huber's everywhere, residuals and Jacobian are scaled by √ρ'; otherwise the Jacobian's part
// along the residual is shrunk by α, 1 − √(1 + 2sρ''/ρ'), the residual by √ρ'/(1 − α).
struct Linearisation {
  Eigen::MatrixXd J;            // robustified; empty when not asked for
  std::vector<double> r;        // the residuals, not robustified (4 per correspondence)
  std::vector<double> weight;   // √ρ' per correspondence
  double cost = 0.0;            // ½ Σ ρ(|r|²), Ceres's cost

  static std::optional<Linearisation> at(const std::vector<std::unique_ptr<ceres::CostFunction>>& costs,
                                         const ceres::LossFunction* loss, const ceres::Manifold& manifold,
                                         const double* model_block, const double* lambda, int k, bool jacobian) {
    Linearisation L;
    const size_t n = costs.size();
    const int t = manifold.TangentSize(), p = t + k;
    Eigen::Matrix<double, 9, Eigen::Dynamic, Eigen::RowMajor> plus(9, t);
    if (jacobian) {
      if (!manifold.PlusJacobian(model_block, plus.data())) return std::nullopt;
      L.J.resize(4 * n, p);
    }
    L.r.resize(4 * n);
    L.weight.resize(n);
    const double* blocks[2] = {model_block, lambda};
    Eigen::Matrix<double, 4, 9, Eigen::RowMajor> JM;
    double Jl_values[8];  // 4 × k, row-major
    double* jacobians[2] = {JM.data(), Jl_values};
    for (size_t q = 0; q < n; ++q) {
      double* r = &L.r[4 * q];
      if (!costs[q]->Evaluate(blocks, r, jacobian ? jacobians : nullptr)) return std::nullopt;
      const Eigen::Map<const Eigen::Vector4d> rv(r);
      if (!rv.allFinite()) return std::nullopt;
      const double sq = rv.squaredNorm();
      double rho[3] = {sq, 1.0, 0.0};
      if (loss) loss->Evaluate(sq, rho);
      L.cost += 0.5 * rho[0];
      L.weight[q] = std::sqrt(std::max(0.0, rho[1]));
      if (!jacobian) continue;
      auto Jq = L.J.middleRows(4 * q, 4);  // written in place: no temporary per correspondence
      Jq.leftCols(t).noalias() = JM * plus;
      Jq.rightCols(k) = Eigen::Map<const Eigen::Matrix<double, 4, Eigen::Dynamic, Eigen::RowMajor>>(Jl_values, 4, k);
      if (!Jq.allFinite()) return std::nullopt;
      if (sq > 0.0 && rho[2] > 0.0 && rho[1] > 0.0) {
        const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * sq * rho[2] / rho[1]);
        const Eigen::RowVectorXd along = rv.transpose() * Jq;
        Jq -= (alpha / sq) * rv * along;
      }
      Jq *= L.weight[q];
    }
    return L;
  }
};

// JᵀJ at the solution, J the robustified Jacobian above, and its eigen-decomposition. The
// covariance of λ is the k × k block of (JᵀJ)⁻¹: what ceres::Covariance computes with
// DENSE_SVD, but from JᵀJ (at most 10 × 10) instead of an SVD of the whole Jacobian (four rows
// per correspondence; it was a tenth of an H estimate's time). JᵀJ too badly conditioned to
// invert — an eigenvalue below 1e-14 of the largest, the singular values of J below 1e-7 of
// the largest that DENSE_SVD refuses at a min_reciprocal_condition_number of 1e-14 — has no
// answer: λ is not determined. (Both agreed to 1e-6 relative on every σ of the test suite,
// bench_estimate_synthetic, bench_estimate_real and the real lens pairs.)
struct NormalEquations {
  const Eigen::MatrixXd* J = nullptr;
  Eigen::VectorXd eigenvalues;   // of JᵀJ, ascending
  Eigen::MatrixXd eigenvectors;  // columns
  int k = 1;                     // λ parameters

  static std::optional<NormalEquations> of(const Linearisation& L, int k) {
    NormalEquations ne;
    ne.J = &L.J;
    ne.k = k;
    const int p = static_cast<int>(L.J.cols());
    if (p < k || L.J.rows() == 0) return std::nullopt;
    Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(p, p);
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(L.J.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(JtJ);  // reads the lower triangle
    if (es.info() != Eigen::Success) return std::nullopt;
    ne.eigenvalues = es.eigenvalues();
    ne.eigenvectors = es.eigenvectors();
    if (!(ne.eigenvalues(p - 1) > 0.0) || !(ne.eigenvalues(0) >= 1e-14 * ne.eigenvalues(p - 1))) return std::nullopt;
    return ne;
  }

  // The λ block of (JᵀJ)⁻¹ (top-left k × k of the result).
  std::optional<Eigen::Matrix2d> lambda_covariance() const {
    const Eigen::MatrixXd V = eigenvectors.bottomRows(k);
    Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
    c.topLeftCorner(k, k) = V * eigenvalues.cwiseInverse().asDiagonal() * V.transpose();
    if (!c.allFinite()) return std::nullopt;
    return c;
  }

  // RefineSummary::lambda_influence: each correspondence's leave-one-out move of λ (robustified
  // rows r̃ = √ρ' r and J's).
  std::vector<Eigen::Vector2d> lambda_influence(const Linearisation& L) const {
    const Eigen::MatrixXd inverse =
        eigenvectors * eigenvalues.cwiseInverse().asDiagonal() * eigenvectors.transpose();  // (JᵀJ)⁻¹
    const size_t n = L.weight.size();
    std::vector<Eigen::Vector2d> moves(n, Eigen::Vector2d::Zero());
    for (size_t q = 0; q < n; ++q) {
      const auto Jq = J->middleRows(4 * static_cast<Eigen::Index>(q), 4);
      const Eigen::Vector4d rq = L.weight[q] * Eigen::Map<const Eigen::Vector4d>(&L.r[4 * q]);
      const Eigen::MatrixXd AJt = inverse * Jq.transpose();  // p × 4
      const Eigen::Matrix4d leverage = Jq * AJt;
      const Eigen::Vector4d u = (Eigen::Matrix4d::Identity() - leverage).ldlt().solve(rq);
      const Eigen::VectorXd move = AJt * u;
      moves[q].head(k) = move.tail(k);
      if (k == 1) moves[q].y() = moves[q].x();
      if (!moves[q].allFinite()) moves[q].setConstant(std::numeric_limits<double>::infinity());
    }
    return moves;
  }

  // The Gauss–Newton change of λ when the residuals change by dr (robustified, J's row order):
  // −[(JᵀJ)⁻¹ Jᵀ dr]_λ, the linearised move of the optimum.
  Eigen::Vector2d lambda_change(const std::vector<double>& dr) const {
    const Eigen::VectorXd g = J->transpose() * Eigen::Map<const Eigen::VectorXd>(dr.data(), dr.size());
    const Eigen::VectorXd step =
        -(eigenvectors * (eigenvalues.cwiseInverse().asDiagonal() * (eigenvectors.transpose() * g)));
    Eigen::Vector2d out = Eigen::Vector2d::Zero();
    out.head(k) = step.tail(k);
    if (k == 1) out.y() = out.x();
    return out;
  }
};

// All correspondences as one Ceres residual block (four rows each), with the robust loss applied
// per correspondence here instead of by Ceres: one residual block per correspondence cost
// Ceres's per-block bookkeeping (evaluation preparation, the manifold's Jacobian product,
// validity checks, the loss corrector) two to three times what the cost functions themselves
// cost. A correspondence's rows are scaled so that the block's cost ½|r̃|² is Σ ½ρ(|r|²) and its
// gradient J̃ᵀr̃ is Σ ρ' Jᵀr exactly, the objective and gradient of the per-correspondence
// problem: r̃ = c r with c = √(ρ/|r|²), J̃ = (ρ'/c) J. Inside Huber's quadratic zone (every
// inlier at the start of a refinement) c = ρ'/c = 1 and the rows are the plain ones; beyond it
// the Gauss–Newton matrix (ρ'²|r|²/ρ) JᵀJ is between 1/2 and 1 of Ceres's ρ' JᵀJ (for Huber):
// a different step, the same optimum.
class AllCorrespondencesCost final : public ceres::CostFunction {
 public:
  AllCorrespondencesCost(const std::vector<std::unique_ptr<ceres::CostFunction>>& costs,
                         const ceres::LossFunction* loss, int k)
      : costs_(costs), loss_(loss), k_(k) {
    set_num_residuals(4 * static_cast<int>(costs.size()));
    mutable_parameter_block_sizes()->assign({9, k});
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    double JM[36], Jl[8];
    double* one[2] = {JM, Jl};
    const bool want = jacobians && (jacobians[0] || jacobians[1]);
    for (size_t q = 0; q < costs_.size(); ++q) {
      double* r = residuals + 4 * q;
      if (!costs_[q]->Evaluate(parameters, r, want ? one : nullptr)) return false;
      double c = 1.0, d = 1.0;
      if (loss_) {
        const double sq = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
        double rho[3];
        loss_->Evaluate(sq, rho);
        if (sq > 0.0 && rho[0] != sq) {
          c = std::sqrt(std::max(0.0, rho[0]) / sq);
          d = c > 0.0 ? rho[1] / c : 0.0;
        } else {
          d = rho[1];  // ρ(s) = s here: c = 1
        }
        for (int j = 0; j < 4; ++j) r[j] *= c;
      }
      if (!want) continue;
      if (jacobians[0])
        for (int j = 0; j < 36; ++j) jacobians[0][36 * q + j] = d * JM[j];
      if (jacobians[1])
        for (int j = 0; j < 4 * k_; ++j) jacobians[1][4 * k_ * q + j] = d * Jl[j];
    }
    return true;
  }

 private:
  const std::vector<std::unique_ptr<ceres::CostFunction>>& costs_;
  const ceres::LossFunction* loss_;
  int k_;
};

}  // namespace

TwoViewModel refine_model(const TwoViewModel& model, const TwoViewData& data, std::span<const int> indices,
                          const RefineOptions& opt, RefineSummary* summary) {
  RefineSummary local;
  RefineSummary& sum = summary ? *summary : local;
  sum = RefineSummary{};
  if (indices.empty() || !model.M.allFinite()) return model;

  std::unique_ptr<ceres::LossFunction> loss;
  if (opt.loss_scale_px > 0) loss = std::make_unique<ceres::HuberLoss>(opt.loss_scale_px);

  const bool separate = opt.distortion == DistortionMode::Separate;
  double lambda[2] = {model.lambda1, model.lambda2};
  if (opt.distortion == DistortionMode::None) lambda[0] = lambda[1] = 0.0;
  if (opt.distortion == DistortionMode::Shared) lambda[0] = 0.5 * (model.lambda1 + model.lambda2);

  double h[9];
  const bool essential = opt.kind == ModelKind::F && opt.focal;
  // H: each correspondence's residuals weighted by h_geometric_weight at the starting model, so
  // that the symmetric transfer residuals measure what the inlier test does (the geometric
  // distance) where H magnifies or shrinks; 1 near the identity.
  std::vector<double> weights(indices.size(), 1.0);
  if (opt.kind == ModelKind::H)
    for (size_t q = 0; q < indices.size(); ++q)
      weights[q] = h_geometric_weight(model.M, lambda[0], separate ? lambda[1] : lambda[0], data.x1[indices[q]],
                                      data.s1, data.s2);
  // One correspondence's residuals (normalised points), owned by the caller.
  auto make_cost = [&](const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, double weight) -> ceres::CostFunction* {
    if (essential)
      return separate ? static_cast<ceres::CostFunction*>(new ECost<2>(x1, x2, data.s1, data.s2, *opt.focal))
                      : new ECost<1>(x1, x2, data.s1, data.s2, *opt.focal);
    if (opt.kind == ModelKind::F)
      return separate ? static_cast<ceres::CostFunction*>(new FCost<2>(x1, x2, data.s1, data.s2))
                      : new FCost<1>(x1, x2, data.s1, data.s2);
    return separate ? static_cast<ceres::CostFunction*>(new HCost<2>(x1, x2, data.s1, data.s2, weight))
                    : new HCost<1>(x1, x2, data.s1, data.s2, weight);
  };
  Eigen::Vector3d k1(1.0, 1.0, 1.0), k2(1.0, 1.0, 1.0);  // K's diagonals (the E family)
  std::unique_ptr<ceres::Manifold> manifold;              // the model block's
  if (essential) {
    k1 = Eigen::Vector3d(opt.focal->x(), opt.focal->x(), 1.0);
    k2 = Eigen::Vector3d(opt.focal->y(), opt.focal->y(), 1.0);
    if (!(k1.allFinite() && k2.allFinite() && k1.x() > 0 && k2.x() > 0)) return model;
    // E = K2ᵀ F K1, onto the essential manifold.
    const Eigen::Matrix3d E = k2.asDiagonal() * model.M * k1.asDiagonal();
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Er = nearest_essential(E / E.norm());
    std::copy(Er.data(), Er.data() + 9, h);
    manifold = std::make_unique<EssentialManifold>();
  } else if (opt.kind == ModelKind::F) {
    const auto unit = unit_rank_two(model.M);  // exactly rank 2, as the manifold needs
    if (!unit) return model;
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Fr = *unit;
    std::copy(Fr.data(), Fr.data() + 9, h);
    manifold = std::make_unique<RankTwoManifold>();
  } else {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Hr = model.M / model.M.norm();
    std::copy(Hr.data(), Hr.data() + 9, h);
    manifold = std::make_unique<ceres::SphereManifold<9>>();
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  costs.reserve(indices.size());
  for (size_t q = 0; q < indices.size(); ++q)
    costs.emplace_back(make_cost(data.x1[indices[q]], data.x2[indices[q]], weights[q]));
  const int k = separate ? 2 : 1;
  // Ceres logs a Jacobian it cannot evaluate (a residual outside the distortion's domain) as an
  // ERROR line on stderr (through glog); here that is an answer, not an error of the user's
  // run. Set once, before the first solve.
  static const bool quiet = [] {
    FLAGS_minloglevel = std::max<int>(FLAGS_minloglevel, google::GLOG_FATAL);
    return true;
  }();
  (void)quiet;

  if (opt.max_iterations > 0) {
    ceres::Problem::Options popt;
    popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(popt);
    AllCorrespondencesCost all(costs, loss.get(), k);
    problem.AddResidualBlock(&all, nullptr, h, lambda);
    problem.SetManifold(h, manifold.get());
    // No bounds on λ (or on s2/s1, which may change sign freely): bounds make Ceres project
    // every step with a line search, a third of the time here. A result outside the plausible
    // λ range is refused below instead.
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
    if (!s.IsSolutionUsable()) return model;
  }
  // The residuals (and with lambda_sigma their Jacobian) at the result; with no iterations
  // asked for, at the start, without a solver: what a zero-iteration Solve would report.
  const bool want_sigma = opt.lambda_sigma && opt.distortion != DistortionMode::None;
  std::optional<Linearisation> at_result;
  if (want_sigma || opt.max_iterations == 0)
    at_result = Linearisation::at(costs, loss.get(), *manifold, h, lambda, k, want_sigma);
  if (opt.max_iterations == 0) {
    if (!at_result) return model;
    sum.initial_cost = sum.final_cost = at_result->cost;
    sum.iterations = 1;  // Ceres counts the evaluation at the start as iteration 0
  }

  TwoViewModel out = model;
  out.M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(h);
  if (essential) out.M = k2.cwiseInverse().asDiagonal() * out.M * k1.cwiseInverse().asDiagonal();  // F = K2⁻ᵀ E K1⁻¹
  out.lambda1 = lambda[0];
  out.lambda2 = separate ? lambda[1] : lambda[0];
  const double norm = out.M.norm();
  if (!out.M.allFinite() || !(norm > 0) || !opt.lambda_range.contains(out)) return model;
  out.M /= norm;
  sum.usable = true;
  if (want_sigma) {
    // Parameters on their manifolds: F 3 + 3 + 1, E 3 + 2, H 8, plus the λ's.
    const int params = manifold->TangentSize() + k;
    // The residual variance per degree of freedom. A correspondence's four residuals carry
    // one degree of freedom for F and E (the correction to the epipolar constraint lies along
    // one direction: |r|² ~ σ²χ²₁ for pixel noise σ) and two for H (the forward and backward
    // transfer errors are one 2D error seen twice, and JᵀJ counts it twice). Dividing the
    // cost by the four residuals instead made σ_λ half the spread of λ over noise draws
    // for F (measured on rendered scenes) and 1/√2 of it for H.
    const int dof_per_match = opt.kind == ModelKind::H ? 2 : 1;
    const int residuals = dof_per_match * static_cast<int>(indices.size());
    const double inf = std::numeric_limits<double>::infinity();
    Eigen::Vector2d sigma_l(inf, inf);
    // RefineSummary::radial_misfit. J_μ from the separate-λ residuals' Jacobian at (λ1, λ2),
    // robustified as J's rows (√ρ'; Huber's ρ'' = 0 needs no more).
    auto radial_misfit_of = [&](const Linearisation& L, double var) -> std::optional<RefineSummary::RadialMisfit> {
      const size_t n = indices.size();
      const int p = static_cast<int>(L.J.cols());
      const double lam2[2] = {lambda[0], separate ? lambda[1] : lambda[0]};
      const double* blocks2[2] = {h, lam2};
      Eigen::MatrixXd A(4 * n, p + 1);
      A.leftCols(p) = L.J;
      Eigen::VectorXd rw(4 * n);
      for (size_t q = 0; q < n; ++q) {
        const Eigen::Vector2d &x1 = data.x1[indices[q]], &x2 = data.x2[indices[q]];
        std::unique_ptr<ceres::CostFunction> cost;
        if (essential) cost = std::make_unique<ECost<2>>(x1, x2, data.s1, data.s2, *opt.focal);
        else if (opt.kind == ModelKind::F) cost = std::make_unique<FCost<2>>(x1, x2, data.s1, data.s2);
        else cost = std::make_unique<HCost<2>>(x1, x2, data.s1, data.s2, weights[q]);
        double r[4], Jl[8];
        double* jac[2] = {nullptr, Jl};
        if (!cost->Evaluate(blocks2, r, jac)) return std::nullopt;
        for (int j = 0; j < 4; ++j) {
          A(4 * q + j, p) = L.weight[q] * (x1.squaredNorm() * Jl[2 * j] + x2.squaredNorm() * Jl[2 * j + 1]);
          rw(4 * q + j) = L.weight[q] * L.r[4 * q + j];
        }
      }
      if (!A.allFinite() || !rw.allFinite()) return std::nullopt;
      Eigen::MatrixXd N = Eigen::MatrixXd::Zero(p + 1, p + 1);
      N.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(N);
      if (es.info() != Eigen::Success) return std::nullopt;
      const Eigen::VectorXd ev = es.eigenvalues();
      if (!(ev(p) > 0.0) || !(ev(0) >= 1e-14 * ev(p))) return std::nullopt;
      const Eigen::MatrixXd inverse = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
      const Eigen::VectorXd step = -(inverse * (A.transpose() * rw));
      RefineSummary::RadialMisfit m;
      m.mu = step(p);
      m.mu_sigma = std::sqrt(std::max(0.0, inverse(p, p) * var));
      const int t = p - k;
      m.lambda_move.x() = step(t);
      m.lambda_move.y() = separate ? step(t + 1) : step(t);
      if (!(std::isfinite(m.mu) && std::isfinite(m.mu_sigma) && m.lambda_move.allFinite())) return std::nullopt;
      return m;
    };
    if (residuals > params) {
      const double variance = 2.0 * sum.final_cost / (residuals - params);
      const auto ne = at_result ? NormalEquations::of(*at_result, k) : std::nullopt;
      if (const auto c = ne ? ne->lambda_covariance() : std::nullopt) {
        for (int j = 0; j < k; ++j) sigma_l[j] = std::sqrt(std::max(0.0, (*c)(j, j) * variance));
        if (!separate) sigma_l[1] = sigma_l[0];
        else {
          const double d = std::sqrt(std::max(0.0, ((*c)(0, 0) + (*c)(1, 1) - 2.0 * (*c)(0, 1)) * variance));
          sum.lambda_difference_sigma = std::isfinite(d) ? d : inf;
        }
        for (int j = 0; j < 2; ++j)
          if (!std::isfinite(sigma_l[j])) sigma_l[j] = inf;
      }
      if (ne && opt.lambda_influence) sum.lambda_influence = ne->lambda_influence(*at_result);
      if (ne && (opt.center_shift > 0.0 || opt.center_shift_own > 0.0) &&
          (opt.distortion == DistortionMode::Shared || opt.center_separate)) {
        // A distortion centre moved by δ along x, then along y, moves that image's normalised
        // points by −δ: the residuals' change (robustified by the loss's weight at the
        // solution, as Ceres's corrector weighs J) moves the optimum by −(JᵀJ)⁻¹ Jᵀ Δr. Move 0:
        // both centres together by center_shift (the common part); moves 1 and 2: image 1's,
        // then image 2's alone by center_shift_own. Independent nuisances: in quadrature.
        const double* blocks[2] = {h, lambda};
        const size_t n = indices.size();
        const std::vector<double>& r0 = at_result->r;
        std::vector<double> dr(4 * n);
        Eigen::Matrix<double, 3, 2> moved2 = Eigen::Matrix<double, 3, 2>::Zero();  // row: move; column: λ1, λ2
        for (int move = 0; move < 3; ++move) {
          const double shift = move == 0 ? opt.center_shift : opt.center_shift_own;
          const bool moves1 = (move == 0 || move == 1) && !opt.center_known[0];
          const bool moves2 = (move == 0 || move == 2) && !opt.center_known[1];
          if (!(shift > 0.0) || !(moves1 || moves2)) continue;
          for (int axis = 0; axis < 2; ++axis) {
            const Eigen::Vector2d step = shift * Eigen::Vector2d::Unit(axis);
            const Eigen::Vector2d step1 = moves1 ? step : Eigen::Vector2d::Zero();
            const Eigen::Vector2d step2 = moves2 ? step : Eigen::Vector2d::Zero();
            for (size_t q = 0; q < n; ++q) {
              const std::unique_ptr<ceres::CostFunction> cost(
                  make_cost(data.x1[indices[q]] - step1, data.x2[indices[q]] - step2, weights[q]));
              double r[4];
              cost->Evaluate(blocks, r, nullptr);
              for (int j = 0; j < 4; ++j) dr[4 * q + j] = at_result->weight[q] * (r[j] - r0[4 * q + j]);
            }
            moved2.row(move) += ne->lambda_change(dr).cwiseAbs2().transpose();
          }
        }
        const Eigen::Vector2d centre = moved2.colwise().sum().transpose().cwiseSqrt();
        if (opt.center_shift_own > 0.0) {
          const Eigen::Matrix2d parts = moved2.bottomRows(2).cwiseSqrt();
          sum.lambda_center_sigma_images = parts.allFinite() ? parts : Eigen::Matrix2d::Constant(inf);
        }
        sum.lambda_center_sigma = centre.allFinite() ? centre : Eigen::Vector2d::Constant(inf);
      }
      if (ne && opt.radial_misfit) sum.radial_misfit = radial_misfit_of(*at_result, variance);
    }
    sum.lambda_sigma = sigma_l;
  }
  return out;
}

}  // namespace radmatch
