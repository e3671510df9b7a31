// BM_f10l1l2: the F10λ1λ2 solver on 1000 pre-generated noise-free general scenes of ten
// correspondences, λ1, λ2 in [−0.7, 0] (independent).
#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/f10l1l2.h"

namespace {

void BM_f10l1l2(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::General, SceneType::General, 10, -0.7, false);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(10);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::f10l1l2(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_f10l1l2);

}  // namespace
