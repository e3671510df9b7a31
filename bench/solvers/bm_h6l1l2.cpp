#include <benchmark/benchmark.h>

#include "samples.h"
#include "solvers/h6l1l2.h"

namespace {

void BM_h6l1l2(benchmark::State& state) {
  using radmatch::synth::SceneType;
  const auto samples = radmatch::bench::make_samples(SceneType::Plane, SceneType::Rotation, 6, -0.7, false);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(2);
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    benchmark::DoNotOptimize(radmatch::h6l1l2(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_h6l1l2);

}  // namespace
