// BM_f9l1l2: the F9λ1λ2 minimal solver on 1000 pre-generated noise-free general scenes,
// λ1, λ2 uniform in [−0.7, 0].
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "data-synth/synth.h"
#include "solvers/f9l1l2.h"

namespace {

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

std::vector<Sample> make_samples(int count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> lambda(-0.7, 0.0);
  std::vector<Sample> samples;
  for (int i = 0; i < count; ++i) {
    radmatch::synth::SceneParams p;
    p.scene = radmatch::synth::SceneType::General;
    p.lambda1 = lambda(rng);
    p.lambda2 = lambda(rng);
    p.n = 9;
    p.seed = 9000 + i;
    const auto scene = radmatch::synth::generate(p);
    Sample s;
    for (const auto& c : scene.matches) {
      s.x1.push_back(scene.truth.cam1.normalize(c.x1));
      s.x2.push_back(scene.truth.cam2.normalize(c.x2));
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

void BM_f9l1l2(benchmark::State& state) {
  static const std::vector<Sample> samples = make_samples(1000);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(24);
  size_t i = 0;
  for (auto _ : state) {
    const Sample& s = samples[i];
    benchmark::DoNotOptimize(radmatch::f9l1l2(s.x1, s.x2, &models));
    benchmark::ClobberMemory();
    i = (i + 1) % samples.size();
  }
}
BENCHMARK(BM_f9l1l2);

}  // namespace
