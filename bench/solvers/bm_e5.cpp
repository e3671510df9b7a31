// BM_e5, BM_e5_sampled: the five-point solver and its sampled-λ variant (issue 16) on
// pre-generated minimal samples of calibrated data-synth general scenes (pinhole for BM_e5,
// shared λ in [−0.7, 0] for BM_e5_sampled, as BM_e6l).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "data-synth/synth.h"
#include "solvers/e5.h"

namespace {

struct CalibratedSample {
  std::vector<Eigen::Vector2d> x1, x2;
  double f1, f2;
};

std::vector<CalibratedSample> make_calibrated_samples(int count, bool distorted) {
  std::vector<CalibratedSample> out;
  for (int i = 0; i < count; ++i) {
    radmatch::synth::SceneParams p;
    p.n = 5;
    p.seed = 300 + i;
    p.lambda1 = p.lambda2 = distorted ? -0.7 * std::fmod(0.6180339887 * (i + 1), 1.0) : 0.0;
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

void BM_e5(benchmark::State& state) {
  const auto samples = make_calibrated_samples(1000, false);
  std::vector<radmatch::TwoViewModel> models;
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i++ % samples.size()];
    benchmark::DoNotOptimize(radmatch::e5(s.x1, s.x2, s.f1, s.f2, &models));
  }
}
BENCHMARK(BM_e5)->Unit(benchmark::kMicrosecond);

void BM_e5_sampled(benchmark::State& state) {
  const auto samples = make_calibrated_samples(1000, true);
  std::vector<radmatch::TwoViewModel> models;
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i++ % samples.size()];
    benchmark::DoNotOptimize(radmatch::e5_sampled_shared(s.x1, s.x2, s.f1, s.f2, &models));
  }
}
BENCHMARK(BM_e5_sampled)->Unit(benchmark::kMicrosecond);

}  // namespace
