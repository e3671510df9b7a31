// Uniform random minimal samples, deterministic for a seed.
#pragma once

#include <cstdint>
#include <random>
#include <span>

namespace radmatch {

class UniformSampler {
 public:
  UniformSampler(int num_data, uint64_t seed) : n_(num_data), rng_(seed) {}

  // k distinct indices in [0, n) (Floyd's algorithm: O(k²) comparisons, no allocation).
  void sample(std::span<int> out) {
    const int k = static_cast<int>(out.size());
    for (int j = n_ - k, filled = 0; j < n_; ++j, ++filled) {
      int t = static_cast<int>(rng_() % static_cast<uint64_t>(j + 1));
      for (int i = 0; i < filled; ++i) {
        if (out[i] == t) {
          t = j;
          break;
        }
      }
      out[filled] = t;
    }
  }

  uint64_t next() { return rng_(); }

 private:
  int n_;
  std::mt19937_64 rng_;
};

}  // namespace radmatch
