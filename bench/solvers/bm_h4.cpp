#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/h4.h"

namespace {

void BM_h4(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::Plane, SceneType::Rotation, 4, 0.0, true);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(1);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::h4(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_h4);

}  // namespace
