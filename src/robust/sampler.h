// Minimal samples, deterministic for a seed: uniform, or PROSAC's progressive ones.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

namespace radmatch {

// out.size() distinct indices in [0, range) (Floyd's algorithm: O(k²) comparisons, no
// allocation).
inline void draw_distinct(std::mt19937_64& rng, int range, std::span<int> out) {
  const int k = static_cast<int>(out.size());
  for (int j = range - k, filled = 0; j < range; ++j, ++filled) {
    int t = static_cast<int>(rng() % static_cast<uint64_t>(j + 1));
    for (int i = 0; i < filled; ++i) {
      if (out[i] == t) {
        t = j;
        break;
      }
    }
    out[filled] = t;
  }
}

class UniformSampler {
 public:
  UniformSampler(int num_data, uint64_t seed) : n_(num_data), rng_(seed) {}

  // k distinct indices in [0, n).
  void sample(std::span<int> out) { draw_distinct(rng_, n_, out); }

  uint64_t next() { return rng_(); }

 private:
  int n_;
  std::mt19937_64 rng_;
};

// PROSAC (Chum & Matas 2005, "Matching with PROSAC — progressive sample consensus"): the data
// are ranked by a quality (order[0] the best), and samples are drawn from a growing top-n
// subset U_n instead of the whole set, so that a good sample comes early when quality
// predicts inlierness, and the draw becomes uniform over all the data at the end.
//
// The growth function: T_n = T_N · C(n, m) / C(N, m), the expected number of samples of
// size m from U_n among T_N uniform samples from all N points, with T_N = growth_samples;
// T'_m = 1 and T'_{n+1} = T'_n + ⌈T_{n+1} − T_n⌉. Sample t (1-based) is drawn for the
// smallest n ≥ m with T'_n ≥ t: it holds the n-th point u_n and m − 1 points drawn uniformly
// from U_{n−1} (for n = m: the top m exactly), so each sample is new to U_n. Once n reaches N
// (after about T_N samples), samples are uniform over all the data.
class ProsacSampler {
 public:
  // order: the data indices best first, a permutation of [0, N); m: the sample size.
  // Throws std::invalid_argument when order is not a permutation or N < m.
  ProsacSampler(std::span<const int> order, int m, uint64_t seed, double growth_samples = 200000.0)
      : order_(order.begin(), order.end()), N_(static_cast<int>(order.size())), m_(m), n_(m), rng_(seed) {
    if (m_ <= 0 || N_ < m_) throw std::invalid_argument("ProsacSampler: fewer data than the sample size");
    std::vector<char> seen(N_, 0);
    for (int i : order_) {
      if (i < 0 || i >= N_ || seen[i]) throw std::invalid_argument("ProsacSampler: the order is not a permutation");
      seen[i] = 1;
    }
    // T_m = T_N · C(m, m) / C(N, m) = T_N · Π_{i<m} (m − i) / (N − i).
    T_n_ = growth_samples;
    for (int i = 0; i < m_; ++i) T_n_ *= static_cast<double>(m_ - i) / (N_ - i);
    T_prime_n_ = 1.0;
  }

  // One sample of out.size() == m data indices, distinct.
  void sample(std::span<int> out) {
    ++t_;
    // Grow U_n while sample t is past the ones scheduled for it.
    while (n_ < N_ && static_cast<double>(t_) > T_prime_n_) {
      const double T_next = T_n_ * (n_ + 1) / (n_ + 1 - m_);  // T_{n+1} from T_n
      T_prime_n_ += std::ceil(T_next - T_n_);
      T_n_ = T_next;
      ++n_;
    }
    if (n_ >= N_) {  // the schedule is over (or U_N is everything from the start): uniform
      draw_distinct(rng_, N_, out.subspan(0, m_));
    } else {
      draw_distinct(rng_, n_ - 1, out.subspan(0, m_ - 1));
      out[m_ - 1] = n_ - 1;
    }
    for (int& j : out) j = order_[j];
  }

  // The subset size n of the last sample (N once the sampling is uniform), and the samples drawn.
  int subset_size() const { return n_; }
  int64_t samples_drawn() const { return t_; }
  bool uniform() const { return n_ >= N_; }

 private:
  std::vector<int> order_;
  int N_, m_, n_;
  int64_t t_ = 0;
  double T_n_ = 0.0, T_prime_n_ = 1.0;
  std::mt19937_64 rng_;
};

}  // namespace radmatch
