// Shared machinery for the solvers' stability tests (issue 3): random data-synth instances in
// normalised distorted coordinates with their truth, the paper's error measures, and a table.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "geometry/two_view_model.h"

namespace radmatch::testing {

struct Instance {
  std::vector<Eigen::Vector2d> x1, x2;  // normalised distorted points (docs/conventions.md)
  Eigen::Matrix3d M;                    // true F or H (unit Frobenius norm)
  double lambda1 = 0.0, lambda2 = 0.0;
};

enum class Truth { F, H };

// n correspondences of a 1000×1000 data-synth scene, noise σ in pixels.
Instance make_instance(synth::SceneType scene, Truth truth, int n, double lambda1, double lambda2,
                       uint64_t seed, double noise_px = 0.0);

// Every solution's matrix and λ's are finite (solvers must never return NaN models).
bool all_finite(const std::vector<TwoViewModel>& models);

// ‖A/‖A‖ − ±B/‖B‖‖ (Frobenius), the sign chosen to make it smallest.
double matrix_relative_error(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth);
// |λ − λ_true| / |λ_true| (absolute error where λ_true = 0).
double lambda_relative_error(double estimate, double truth);

// Per instance: the solution closest to the truth, its log10 errors, and whether it failed
// (no solution with matrix and λ errors ≤ 1e-6). NaN in any solution is counted separately.
class StabilityStats {
 public:
  explicit StabilityStats(std::string name, bool check_lambda = true)
      : name_(std::move(name)), check_lambda_(check_lambda) {}
  void add(const std::vector<TwoViewModel>& solutions, const Instance& truth);
  int instances() const { return instances_; }
  int nan_solutions() const { return nans_; }
  double failure_rate() const;
  double median_log10_lambda_error() const;  // the worse of λ1, λ2 for two-λ solvers
  double median_log10_matrix_error() const;
  double mean_solutions() const { return instances_ ? double(total_solutions_) / instances_ : 0.0; }
  std::string table_row() const;  // prints one line for the test log
  static std::string table_header();

 private:
  std::string name_;
  bool check_lambda_;
  int instances_ = 0, failures_ = 0, nans_ = 0;
  long total_solutions_ = 0;
  std::vector<double> log_lambda_, log_matrix_;
};

double median(std::vector<double> v);

}  // namespace radmatch::testing
