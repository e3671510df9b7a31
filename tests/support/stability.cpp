#include "support/stability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace radmatch::testing {

bool all_finite(const std::vector<TwoViewModel>& models) {
  for (const auto& m : models)
    if (!m.M.allFinite() || !std::isfinite(m.lambda1) || !std::isfinite(m.lambda2)) return false;
  return true;
}


Instance make_instance(synth::SceneType scene, Truth truth, int n, double lambda1, double lambda2,
                       uint64_t seed, double noise_px) {
  synth::SceneParams p;
  p.scene = scene;
  p.lambda1 = lambda1;
  p.lambda2 = lambda2;
  p.n = n;
  p.seed = seed;
  p.noise_px = noise_px;
  const synth::Scene s = synth::generate(p);
  Instance inst;
  inst.M = truth == Truth::F ? *s.truth.F : *s.truth.H;
  inst.lambda1 = lambda1;
  inst.lambda2 = lambda2;
  for (const auto& c : s.matches) {
    inst.x1.push_back(s.truth.cam1.normalize(c.x1));
    inst.x2.push_back(s.truth.cam2.normalize(c.x2));
  }
  return inst;
}

double matrix_relative_error(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth) {
  const double ne = estimate.norm(), nt = truth.norm();
  if (!(ne > 0.0) || !(nt > 0.0)) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d a = estimate / ne, b = truth / nt;
  return std::min((a - b).norm(), (a + b).norm());
}

double lambda_relative_error(double estimate, double truth) {
  const double d = std::abs(estimate - truth);
  return truth != 0.0 ? d / std::abs(truth) : d;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

void StabilityStats::add(const std::vector<TwoViewModel>& solutions, const Instance& truth) {
  ++instances_;
  total_solutions_ += static_cast<long>(solutions.size());
  double best = std::numeric_limits<double>::infinity(), best_l = best, best_m = best;
  for (const auto& s : solutions) {
    if (!s.M.allFinite() || !std::isfinite(s.lambda1) || !std::isfinite(s.lambda2)) {
      ++nans_;
      continue;
    }
    const double em = matrix_relative_error(s.M, truth.M);
    const double el = check_lambda_ ? std::max(lambda_relative_error(s.lambda1, truth.lambda1),
                                               lambda_relative_error(s.lambda2, truth.lambda2))
                                    : 0.0;
    if (std::max(em, el) < best) {
      best = std::max(em, el);
      best_l = el;
      best_m = em;
    }
  }
  if (!(best <= 1e-6)) ++failures_;
  constexpr double kFloor = 1e-18;  // log10 of an exact answer
  log_lambda_.push_back(std::log10(std::max(best_l, kFloor)));
  log_matrix_.push_back(std::log10(std::max(best_m, kFloor)));
}

double StabilityStats::failure_rate() const { return instances_ ? double(failures_) / instances_ : 1.0; }
double StabilityStats::median_log10_lambda_error() const { return median(log_lambda_); }
double StabilityStats::median_log10_matrix_error() const { return median(log_matrix_); }

std::string StabilityStats::table_header() {
  return "solver      instances  median_log10_lambda  median_log10_matrix  failure_rate  mean_solutions";
}

std::string StabilityStats::table_row() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-10s  %9d  %19.2f  %19.2f  %11.2f%%  %14.2f", name_.c_str(), instances_,
                check_lambda_ ? median_log10_lambda_error() : std::numeric_limits<double>::quiet_NaN(),
                median_log10_matrix_error(), 100.0 * failure_rate(), mean_solutions());
  return buf;
}

}  // namespace radmatch::testing
