// BM_e6l: E6λ on pre-generated minimal samples of calibrated general scenes (issue 8).
// BM_e6l_eigenvalue_floor: the part of each of e6l's three frames that no template of this
// problem avoids, the eigenvalues of one 56 × 56 matrix (52 solutions need at least 52 × 52):
// Eigen's Hessenberg reduction and hqr, as e6l runs them, on random matrices.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "data-synth/synth.h"
#include "solvers/algebra/eigenvalues.h"
#include "solvers/e6l.h"

namespace {

struct CalibratedSample {
  std::vector<Eigen::Vector2d> x1, x2;
  double f1, f2;
};

std::vector<CalibratedSample> make_calibrated_samples(int count) {
  std::vector<CalibratedSample> out;
  for (int i = 0; i < count; ++i) {
    radmatch::synth::SceneParams p;
    p.n = 6;
    p.seed = 300 + i;
    p.lambda1 = p.lambda2 = -0.7 * std::fmod(0.6180339887 * (i + 1), 1.0);
    const radmatch::synth::Scene s = radmatch::synth::generate(p);
    CalibratedSample c{{}, {}, s.truth.focal1_px / s.truth.cam1.scale, s.truth.focal2_px / s.truth.cam2.scale};
    for (const auto& m : s.matches) {
      c.x1.push_back(s.truth.cam1.normalize(m.x1));
      c.x2.push_back(s.truth.cam2.normalize(m.x2));
    }
    out.push_back(std::move(c));
  }
  return out;
}

void BM_e6l(benchmark::State& state) {
  const auto samples = make_calibrated_samples(200);
  std::vector<radmatch::TwoViewModel> models;
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i++ % samples.size()];
    benchmark::DoNotOptimize(radmatch::e6l(s.x1, s.x2, s.f1, s.f2, &models));
  }
}
BENCHMARK(BM_e6l)->Unit(benchmark::kMicrosecond);

void BM_e6l_eigenvalue_floor(benchmark::State& state) {
  using M56 = Eigen::Matrix<double, 56, 56>;
  std::srand(5);
  std::vector<M56> matrices(20);
  for (auto& m : matrices) m = M56::Random();
  double wr[56], wi[56];
  size_t i = 0;
  for (auto _ : state) {
    const M56 H = Eigen::HessenbergDecomposition<M56>(matrices[i++ % matrices.size()]).matrixH();
    benchmark::DoNotOptimize(radmatch::linalg::hessenberg_eigenvalues<56>(H, wr, wi));
  }
}
BENCHMARK(BM_e6l_eigenvalue_floor)->Unit(benchmark::kMicrosecond);

}  // namespace
