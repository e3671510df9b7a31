// The generator data-synth draws from: portable, so the same seed gives the same scene with
// any standard library.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace radmatch::synth {

// A portable generator: mt19937_64 is fully specified, and we derive uniforms and normals from
// its raw bits ourselves (the standard distributions differ between library implementations).
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // Box–Muller
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  Eigen::Vector3d unit_vector() {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(normal(), normal(), normal());
    while (v.norm() < 1e-6);
    return v.normalized();
  }
  uint64_t index(uint64_t n) { return engine_() % n; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace radmatch::synth
