#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/f7.h"

namespace {

void BM_f7(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::General, SceneType::General, 7, 0.0, true);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(3);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::f7(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_f7);

}  // namespace
