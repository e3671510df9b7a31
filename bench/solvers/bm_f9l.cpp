// F9λ on 1000 pre-generated noise-free minimal samples (general scenes, shared λ in [−0.7, 0]).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "data-synth/synth.h"
#include "solvers/f9l.h"

namespace {

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

std::vector<Sample> make_samples(int count, int n_points) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> lambda_dist(-0.7, 0.0);
  std::vector<Sample> samples;
  for (int k = 0; k < count; ++k) {
    radmatch::synth::SceneParams p;
    p.scene = radmatch::synth::SceneType::General;
    p.lambda1 = p.lambda2 = lambda_dist(rng);
    p.n = n_points;
    p.seed = 7000 + k;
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

void run(benchmark::State& state, int n_points) {
  const std::vector<Sample> samples = make_samples(1000, n_points);
  std::vector<radmatch::TwoViewModel> models;
  models.reserve(16);
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const Sample& s = samples[i];
    solutions += radmatch::f9l(s.x1, s.x2, &models);
    benchmark::DoNotOptimize(models.data());
    if (++i == samples.size()) i = 0;
  }
  state.counters["solutions"] = benchmark::Counter(double(solutions) / state.iterations());
}

void BM_f9l(benchmark::State& state) { run(state, 9); }
void BM_f9l_lsq30(benchmark::State& state) { run(state, 30); }

}  // namespace

BENCHMARK(BM_f9l);
BENCHMARK(BM_f9l_lsq30);
