#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/h5l.h"

namespace {

void BM_h5l(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::Plane, SceneType::Rotation, 5, -0.7, true);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(9);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::h5l(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_h5l);

}  // namespace
