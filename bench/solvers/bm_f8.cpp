#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/f8.h"

namespace {

void BM_f8(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::General, SceneType::General, 8, 0.0, true);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(1);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::f8(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_f8);

}  // namespace
