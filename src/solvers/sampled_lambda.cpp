#include "solvers/sampled_lambda.h"

#include <algorithm>

#include "solvers/f7.h"
#include "solvers/h4.h"

namespace radmatch {
namespace {

using PinholeSolver = int (*)(std::span<const Eigen::Vector2d>, std::span<const Eigen::Vector2d>,
                              std::vector<TwoViewModel>*);

constexpr int kMaxSample = 7;

int sampled(PinholeSolver solve, int m, bool separate, std::span<const double> grid,
            std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
            std::vector<TwoViewModel>* models) {
  models->clear();
  if (static_cast<int>(x1.size()) < m || static_cast<int>(x2.size()) < m) return 0;
  std::array<Eigen::Vector2d, kMaxSample> p1, p2;
  const std::span<Eigen::Vector2d> s1(p1.data(), m), s2(p2.data(), m);
  thread_local std::vector<TwoViewModel> solutions;  // no allocation per draw
  for (const double l1 : grid) {
    if (!undistort_sample(x1, l1, s1)) continue;
    for (const double l2 : grid) {
      if (!separate && l2 != l1) continue;
      if (!undistort_sample(x2, l2, s2)) continue;
      solve(s1, s2, &solutions);
      for (TwoViewModel s : solutions) {
        s.lambda1 = l1;
        s.lambda2 = l2;
        models->push_back(s);
      }
    }
  }
  return static_cast<int>(models->size());
}

}  // namespace

LambdaGrid sampled_lambda_grid(double lo, double hi) {
  LambdaGrid g;
  for (const double l : kSampledLambdas) {
    const double v = std::clamp(l, lo, hi);
    if (std::find(g.values.begin(), g.values.begin() + g.size, v) == g.values.begin() + g.size) g.values[g.size++] = v;
  }
  return g;
}

int sampled_on_grid(ModelKind kind, bool separate, std::span<const double> grid, std::span<const Eigen::Vector2d> x1,
                    std::span<const Eigen::Vector2d> x2, std::vector<TwoViewModel>* models) {
  return kind == ModelKind::H ? sampled(&h4, 4, separate, grid, x1, x2, models)
                              : sampled(&f7, 7, separate, grid, x1, x2, models);
}

bool undistort_sample(std::span<const Eigen::Vector2d> x, double lambda, std::span<Eigen::Vector2d> out) {
  for (size_t i = 0; i < out.size(); ++i) {
    const double w = 1.0 + lambda * x[i].squaredNorm();
    if (!(w > 1e-6)) return false;
    out[i] = x[i] / w;
  }
  return true;
}

int f7_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                      std::vector<TwoViewModel>* models) {
  return sampled(&f7, 7, false, kSampledLambdas, x1, x2, models);
}
int f7_sampled_separate(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        std::vector<TwoViewModel>* models) {
  return sampled(&f7, 7, true, kSampledLambdas, x1, x2, models);
}
int h4_sampled_shared(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                      std::vector<TwoViewModel>* models) {
  return sampled(&h4, 4, false, kSampledLambdas, x1, x2, models);
}
int h4_sampled_separate(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        std::vector<TwoViewModel>* models) {
  return sampled(&h4, 4, true, kSampledLambdas, x1, x2, models);
}

}  // namespace radmatch
