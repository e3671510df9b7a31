// Pre-generated random samples for the solver benchmarks: normalised distorted points from
// data-synth scenes (1000×1000 images), generated once before the timed loop.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "data-synth/synth.h"

namespace radmatch::bench {

struct Sample {
  std::vector<Eigen::Vector2d> x1, x2;
};

// count samples of n correspondences; scenes alternate between scene_a and scene_b. λ1, λ2 are
// drawn uniformly in [lambda_lo, 0] (equal when shared is true).
inline std::vector<Sample> make_samples(synth::SceneType scene_a, synth::SceneType scene_b, int n, double lambda_lo,
                                        bool shared, int count = 1000, uint64_t seed = 100) {
  std::vector<Sample> out;
  out.reserve(count);
  for (int i = 0; i < count; ++i) {
    synth::SceneParams p;
    p.scene = i % 2 ? scene_b : scene_a;
    p.n = n;
    p.seed = seed + i;
    // A cheap deterministic spread of λ from the index (the scene generator draws the rest).
    const double u1 = std::fmod(0.6180339887 * (i + 1), 1.0), u2 = std::fmod(0.7548776662 * (i + 1), 1.0);
    p.lambda1 = lambda_lo * u1;
    p.lambda2 = shared ? p.lambda1 : lambda_lo * u2;
    const synth::Scene s = synth::generate(p);
    Sample smp;
    for (const auto& c : s.matches) {
      smp.x1.push_back(s.truth.cam1.normalize(c.x1));
      smp.x2.push_back(s.truth.cam2.normalize(c.x2));
    }
    out.push_back(std::move(smp));
  }
  return out;
}

}  // namespace radmatch::bench
