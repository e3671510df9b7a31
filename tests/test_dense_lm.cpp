// The dense Levenberg–Marquardt loop (refine/dense_lm.h) on problems with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "refine/dense_lm.h"

using namespace radmatch;

namespace {

// y = a·exp(b·t) + noise, fitted in (a, b) on a Euclidean chart; counts the evaluations.
struct ExpFit {
  struct Point {
    double cost = 0.0;
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
  };
  std::vector<double> t, y;
  Eigen::Vector2d x, saved;
  int evaluations = 0, undos = 0;

  std::optional<Point> linearise(bool jacobian) {
    ++evaluations;
    Point p;
    p.r.resize(static_cast<Eigen::Index>(t.size()));
    if (jacobian) p.J.resize(p.r.size(), 2);
    for (size_t i = 0; i < t.size(); ++i) {
      const double e = std::exp(x.y() * t[i]);
      p.r[i] = x.x() * e - y[i];
      if (jacobian) {
        p.J(i, 0) = e;
        p.J(i, 1) = x.x() * t[i] * e;
      }
    }
    p.cost = 0.5 * p.r.squaredNorm();
    if (!std::isfinite(p.cost)) return std::nullopt;
    return p;
  }
  bool try_step(const Eigen::VectorXd& d) {
    saved = x;
    x += d;
    return x.allFinite();
  }
  void undo() {
    x = saved;
    ++undos;
  }
  double norm() const { return x.norm(); }
};

ExpFit make_fit(double a, double b, double noise, Eigen::Vector2d start) {
  ExpFit f;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, noise);
  for (int i = 0; i < 40; ++i) {
    f.t.push_back(0.05 * i);
    f.y.push_back(a * std::exp(b * f.t.back()) + n(rng));
  }
  f.x = start;
  return f;
}

}  // namespace

TEST(DenseLm, NoiseFreeFitReachesTheTruthFromFarOff) {
  ExpFit f = make_fit(2.0, -1.5, 0.0, {0.5, 1.0});
  const DenseLmSummary s = dense_lm(f, DenseLmOptions{});
  ASSERT_TRUE(s.usable);
  EXPECT_NEAR(f.x.x(), 2.0, 1e-6);
  EXPECT_NEAR(f.x.y(), -1.5, 1e-6);
  EXPECT_LT(s.final_cost, 1e-12);
  EXPECT_GT(s.initial_cost, s.final_cost);
  EXPECT_GT(s.iterations, 1);
}

// With noise: with tolerances near zero the loop ends at a stationary point (the gradient
// vanishes), and at the default ones within their relative cost change of that optimum.
TEST(DenseLm, NoisyFitEndsAtTheLeastSquaresOptimum) {
  DenseLmOptions tight;
  tight.function_tolerance = 1e-15;
  tight.parameter_tolerance = 1e-15;
  tight.gradient_tolerance = 1e-13;
  tight.max_iterations = 500;
  ExpFit exact = make_fit(2.0, -1.5, 0.05, {1.0, 0.0});
  const DenseLmSummary best = dense_lm(exact, tight);
  const auto p = exact.linearise(true);
  ASSERT_TRUE(p);
  EXPECT_LT((p->J.transpose() * p->r).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_NEAR(exact.x.x(), 2.0, 0.1);
  EXPECT_NEAR(exact.x.y(), -1.5, 0.1);
  ExpFit f = make_fit(2.0, -1.5, 0.05, {1.0, 0.0});
  const DenseLmSummary s = dense_lm(f, DenseLmOptions{});
  EXPECT_LE(s.final_cost - best.final_cost, 1e-5 * best.final_cost);
  EXPECT_LT((f.x - exact.x).norm(), 1e-3);
}

// A rejected step is undone: the cost never rises, whatever the start's trust radius.
TEST(DenseLm, CostNeverRisesAndRejectedStepsAreUndone) {
  DenseLmOptions o;
  o.initial_radius = 1e12;  // Gauss–Newton's full step from far off overshoots
  ExpFit f = make_fit(2.0, -1.5, 0.0, {10.0, 3.0});
  const DenseLmSummary s = dense_lm(f, o);
  EXPECT_LE(s.final_cost, s.initial_cost);
  EXPECT_NEAR(0.5 * f.linearise(false)->r.squaredNorm(), s.final_cost, 1e-12 * (1.0 + s.final_cost));
  EXPECT_GT(f.undos, 0);
}

TEST(DenseLm, IterationCapIsKept) {
  DenseLmOptions o;
  o.max_iterations = 2;
  ExpFit f = make_fit(2.0, -1.5, 0.0, {0.5, 1.0});
  const DenseLmSummary s = dense_lm(f, o);
  EXPECT_LE(s.iterations, 3);  // the start and two steps
}
