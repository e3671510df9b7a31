// Issue 4's synthetic acceptance measurement: robust estimation on data-synth scenes
// (500 correspondences, 50 % outliers, σ = 0.5 px, 1000×1000, 50 seeds), radmatch's
// distortion-aware families against the pinhole baseline on the same data.
// Prints per configuration and hypothesis generator (every registered one of the family, the
// default first): median |λ − λ_true|, inlier recall and precision, median time, the seeds with
// no model and those with a λ more than 0.02 off (a wrong basin). And what the data allow:
// the median |λ − λ_true| of the same refinement started at the true model on the true
// inliers (an oracle search: what is left is the noise's), and the median σ(λ) the estimate
// reports. A generator whose error is the oracle's has nothing left to gain from searching.
//   usage: estimate_synthetic [seeds=50 [SOLVER]]   (SOLVER: only that generator's rows;
//   RADMATCH_BENCH_PINHOLE_F / _H choose the pinhole model's search, pinhole_search_env.h)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"
#include "refine/refine.h"
#include "solvers/registry.h"
#include "pinhole_search_env.h"

using namespace radmatch;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Config {
  const char* name;
  synth::SceneType scene;
  double l1, l2;
  ModelKind kind;
  DistortionMode mode;
};

void run(const Config& c, DistortionMode mode, int seeds, const std::string& forced_solver = {}) {
  std::vector<double> dl1, dl2, recall, precision, ms, cpu_ms, oracle1, oracle2, sigma1, sigma2;
  int failures = 0, off = 0;  // no model; a λ more than 0.02 off
  std::string solver;
  for (int seed = 1; seed <= seeds; ++seed) {
    synth::SceneParams p;
    p.scene = c.scene;
    p.lambda1 = c.l1;
    p.lambda2 = c.l2;
    p.noise_px = 0.5;
    p.outlier_fraction = 0.5;
    p.n = 500;
    p.seed = static_cast<uint64_t>(seed);
    const synth::Scene s = synth::generate(p);
    TwoViewData d;
    d.s1 = s.truth.cam1.scale;
    d.s2 = s.truth.cam2.scale;
    int n_true = 0;
    std::vector<int> true_inliers;
    for (const auto& m : s.matches) {
      if (m.inlier) true_inliers.push_back(static_cast<int>(d.x1.size()));
      d.x1.push_back(s.truth.cam1.normalize(m.x1));
      d.x2.push_back(s.truth.cam2.normalize(m.x2));
      n_true += m.inlier;
    }
    EstimateOptions o;
    const std::optional<Eigen::Matrix3d>& true_matrix = c.kind == ModelKind::F ? s.truth.F : s.truth.H;
    if (mode != DistortionMode::None && true_matrix) {
      TwoViewModel start;
      start.M = *true_matrix;
      start.lambda1 = c.l1;
      start.lambda2 = c.l2;
      const RefineOptions ro = RefineOptions::for_family(c.kind, mode, o.threshold.of(c.kind), o.lambda_range,
                                                         o.refinement.max_iterations);
      const TwoViewModel oracle = refine_model(start, d, true_inliers, ro);
      oracle1.push_back(std::abs(oracle.lambda1 - c.l1));
      oracle2.push_back(std::abs(oracle.lambda2 - c.l2));
    }
    o.ransac.seed = static_cast<uint64_t>(seed);
    o.solver = forced_solver;
    bench::apply_pinhole_search_env(o);
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    FamilyResult r;
    try {
      r = estimate_family(d, {}, c.kind, mode, o);
    } catch (const std::exception& e) {
      std::printf("%-34s %-9s skipped: %s\n", c.name, distortion_mode_name(mode), e.what());
      return;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu_ms.push_back(1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    solver = r.solver;
    if (!r.found) {
      ++failures;
      recall.push_back(0.0);
      continue;
    }
    int hit = 0;
    for (int i : r.inliers) hit += s.matches[i].inlier;
    recall.push_back(static_cast<double>(hit) / n_true);
    precision.push_back(r.inliers.empty() ? 0.0 : static_cast<double>(hit) / r.inliers.size());
    dl1.push_back(std::abs(r.model.lambda1 - c.l1));
    dl2.push_back(std::abs(r.model.lambda2 - c.l2));
    if (r.lambda.sigma) {
      sigma1.push_back(r.lambda.sigma->x());
      sigma2.push_back(r.lambda.sigma->y());
    }
    if (mode != DistortionMode::None) off += std::max(dl1.back(), dl2.back()) > 0.02;
  }
  std::printf("%-38s %-9s %-16s %8.4f %8.4f %7.3f %9.3f %9.1f %9.1f %5d %5d | %8.4f %8.4f %8.4f %8.4f\n", c.name,
              distortion_mode_name(mode), solver.c_str(), median(dl1), median(dl2), median(recall), median(precision),
              median(ms), median(cpu_ms), failures, off, median(oracle1), median(oracle2), median(sigma1), median(sigma2));
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string only = argc > 2 ? argv[2] : "";
  const Config configs[] = {
      {"F general, shared lambda -0.3", synth::SceneType::General, -0.3, -0.3, ModelKind::F, DistortionMode::Shared},
      {"F general, lambda1 -0.2 lambda2 -0.4", synth::SceneType::General, -0.2, -0.4, ModelKind::F, DistortionMode::Separate},
      {"H plane, lambda1 -0.2 lambda2 -0.4", synth::SceneType::Plane, -0.2, -0.4, ModelKind::H, DistortionMode::Separate},
      {"H plane, shared lambda -0.3", synth::SceneType::Plane, -0.3, -0.3, ModelKind::H, DistortionMode::Shared},
  };
  std::printf("500 correspondences, 50%% outliers, sigma 0.5 px, 1000x1000, %d seeds; medians over seeds\n", seeds);
  std::printf("%-38s %-9s %-16s %8s %8s %7s %9s %9s %9s %5s %5s | %8s %8s %8s %8s\n", "configuration", "model", "solver",
              "|dl1|", "|dl2|", "recall", "precision", "wall_ms", "cpu_ms", "fail", ">0.02", "oracle1", "oracle2",
              "sigma1", "sigma2");
  for (const Config& c : configs) {
    // Every registered generator of the family (the default first), then the pinhole baseline.
    const SolverInfo& by_default = default_solver(c.kind, c.mode);
    if (only.empty() || only == by_default.name) run(c, c.mode, seeds);
    for (const SolverInfo& s : all_solvers())
      if (s.kind == c.kind && s.distortion == c.mode && &s != &by_default && (only.empty() || only == s.name))
        run(c, c.mode, seeds, s.name);
    if (only.empty()) run(c, DistortionMode::None, seeds);
  }
  return 0;
}
