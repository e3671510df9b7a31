// H5λ1λ2 on 1000 pre-generated noise-free minimal samples: plane and pure-rotation scenes
// alternately, λ1 and λ2 independent in [−0.7, 0].
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "data-synth/synth.h"
#include "solvers/h5l1l2.h"

namespace {

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

std::vector<Sample> make_samples(int count) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> lambda_dist(-0.7, 0.0);
  std::vector<Sample> samples;
  for (int k = 0; k < count; ++k) {
    radmatch::synth::SceneParams p;
    p.scene = k % 2 ? radmatch::synth::SceneType::Plane : radmatch::synth::SceneType::Rotation;
    p.lambda1 = lambda_dist(rng);
    p.lambda2 = lambda_dist(rng);
    p.n = 5;
    p.seed = 9000 + k;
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

void BM_h5l1l2(benchmark::State& state) {
  const std::vector<Sample> samples = make_samples(1000);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(16);
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const Sample& s = samples[i];
    solutions += radmatch::h5l1l2(s.x1, s.x2, &models);
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
  state.counters["solutions"] = benchmark::Counter(double(solutions) / state.iterations());
}

}  // namespace

BENCHMARK(BM_h5l1l2);
