#include <benchmark/benchmark.h>

#include <vector>

#include "data-synth/synth.h"
#include "solvers/h4.h"

namespace {

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

// 1000 minimal samples of plane and rotation scenes with λ = 0, normalised coordinates.
std::vector<Sample> make_samples() {
  std::vector<Sample> out;
  for (int i = 0; i < 1000; ++i) {
    radmatch::synth::SceneParams p;
    p.scene = i % 2 ? radmatch::synth::SceneType::Plane : radmatch::synth::SceneType::Rotation;
    p.n = 4;
    p.seed = 100 + i;
    const auto s = radmatch::synth::generate(p);
    Sample smp;
    for (const auto& c : s.matches) {
      smp.x1.push_back(s.truth.cam1.normalize(c.x1));
      smp.x2.push_back(s.truth.cam2.normalize(c.x2));
    }
    out.push_back(std::move(smp));
  }
  return out;
}

void BM_h4(benchmark::State& state) {
  const std::vector<Sample> samples = make_samples();
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(1);
  size_t i = 0;
  for (auto _ : state) {
    const Sample& s = samples[i];
    benchmark::DoNotOptimize(radmatch::h4(s.x1, s.x2, &models));
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
}
BENCHMARK(BM_h4);

}  // namespace
