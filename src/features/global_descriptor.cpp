#include "features/global_descriptor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

namespace radmatch {
namespace {

// Runs body(i) for i in [0, n) on `threads` threads, in contiguous blocks.
template <class Body>
void parallel_for(int n, int threads, Body body) {
  threads = std::max(1, std::min(threads, n / 256 + 1));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int i = static_cast<int>(int64_t(n) * t / threads); i < int64_t(n) * (t + 1) / threads; ++i) body(i);
    });
  for (auto& th : pool) th.join();
}

// The word nearest to unit-norm x: the largest x·c − |c|²/2 (|x − c|² = 1 − 2x·c + |c|²);
// ties to the lower index. `half_norms[w]` = |c_w|²/2.
int nearest_word(const float* x, const cv::Mat& words, const std::vector<float>& half_norms, float* score = nullptr) {
  int best = 0;
  float best_s = -std::numeric_limits<float>::infinity();
  for (int w = 0; w < words.rows; ++w) {
    const float s = dot(x, words.ptr<float>(w), kSiftDims) - half_norms[w];
    if (s > best_s) {
      best_s = s;
      best = w;
    }
  }
  if (score) *score = best_s;
  return best;
}

std::vector<float> half_norms_of(const cv::Mat& words) {
  std::vector<float> h(words.rows);
  for (int w = 0; w < words.rows; ++w) h[w] = 0.5f * dot(words.ptr<float>(w), words.ptr<float>(w), kSiftDims);
  return h;
}

float squared_distance(const float* a, const float* b) {
  float s = 0.0f;
  for (int i = 0; i < kSiftDims; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s;
}

// k-means++ (Arthur & Vassilvitskii 2007): each next start drawn with probability ∝ the squared
// distance to the nearest start so far. Uniforms from the raw bits of mt19937_64 (portable).
cv::Mat kmeans_pp_starts(const cv::Mat& x, int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const int n = x.rows;
  cv::Mat words(0, kSiftDims, CV_32F);
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  int pick = static_cast<int>(rng() % static_cast<uint64_t>(n));
  while (words.rows < k) {
    words.push_back(x.row(pick));
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], static_cast<double>(squared_distance(x.ptr<float>(i), x.ptr<float>(pick))));
      total += d2[i];
    }
    if (!(total > 0.0)) break;  // every sample is a start already: fewer distinct samples than k
    double r = uniform() * total;
    pick = n - 1;
    for (int i = 0; i < n; ++i) {
      r -= d2[i];
      if (r < 0.0 && d2[i] > 0.0) {
        pick = i;
        break;
      }
    }
  }
  return words;
}

}  // namespace

float dot(const float* a, const float* b, int n) {
  float s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int l = 0; l < 8; ++l) s[l] += a[i + l] * b[i + l];
  for (; i < n; ++i) s[i % 8] += a[i] * b[i];  // the tail (n not a multiple of 8)
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

cv::Mat root_sift(const cv::Mat& desc) {
  if (desc.empty()) return cv::Mat(0, kSiftDims, CV_32F);
  if (desc.type() != CV_32F || desc.cols != kSiftDims) throw std::invalid_argument("root_sift: needs n x 128 CV_32F");
  cv::Mat out(desc.rows, kSiftDims, CV_32F);
  for (int r = 0; r < desc.rows; ++r) {
    const float* d = desc.ptr<float>(r);
    float* o = out.ptr<float>(r);
    double l1 = 0.0;
    for (int i = 0; i < kSiftDims; ++i) l1 += std::abs(d[i]);
    for (int i = 0; i < kSiftDims; ++i) o[i] = l1 > 0.0 ? static_cast<float>(std::sqrt(std::abs(d[i]) / l1)) : 0.0f;
  }
  return out;
}

VladVocabulary train_vocabulary(const cv::Mat& x, const VocabularyOptions& o) {
  if (x.rows < 1 || x.cols != kSiftDims || x.type() != CV_32F)
    throw std::invalid_argument("train_vocabulary: needs at least one 128-float sample");
  if (o.words < 1) throw std::invalid_argument("train_vocabulary: needs at least one word");
  const int n = x.rows;
  cv::Mat words = kmeans_pp_starts(x, std::min(o.words, n), o.seed);
  const int k = words.rows;
  std::vector<int> label(n, -1), next(n);
  std::vector<float> score(n);
  for (int it = 0; it < std::max(1, o.max_iterations); ++it) {
    const std::vector<float> half = half_norms_of(words);
    parallel_for(n, o.threads, [&](int i) { next[i] = nearest_word(x.ptr<float>(i), words, half, &score[i]); });
    if (next == label) break;
    label = next;
    // New words: the means of their samples, summed in sample order (deterministic).
    std::vector<double> sum(static_cast<size_t>(k) * kSiftDims, 0.0);
    std::vector<int> count(k, 0);
    for (int i = 0; i < n; ++i) {
      const float* xi = x.ptr<float>(i);
      double* s = &sum[static_cast<size_t>(label[i]) * kSiftDims];
      for (int d = 0; d < kSiftDims; ++d) s[d] += xi[d];
      ++count[label[i]];
    }
    for (int w = 0; w < k; ++w) {
      float* c = words.ptr<float>(w);
      if (count[w] > 0) {
        for (int d = 0; d < kSiftDims; ++d) c[d] = static_cast<float>(sum[static_cast<size_t>(w) * kSiftDims + d] / count[w]);
        continue;
      }
      // An empty cluster restarts at the worst-served sample (largest distance 1 − 2·score).
      const int far = static_cast<int>(std::min_element(score.begin(), score.end()) - score.begin());
      x.row(far).copyTo(words.row(w));
      score[far] = std::numeric_limits<float>::infinity();
    }
  }
  return VladVocabulary{words};
}

std::vector<float> vlad(const cv::Mat& x, const VladVocabulary& voc) {
  const int k = voc.size();
  std::vector<float> v(static_cast<size_t>(k) * kSiftDims, 0.0f);
  if (x.empty() || k == 0) return v;
  const std::vector<float> half = half_norms_of(voc.words);
  std::vector<double> acc(v.size(), 0.0);
  for (int i = 0; i < x.rows; ++i) {
    const float* xi = x.ptr<float>(i);
    const int w = nearest_word(xi, voc.words, half);
    const float* c = voc.words.ptr<float>(w);
    double* a = &acc[static_cast<size_t>(w) * kSiftDims];
    for (int d = 0; d < kSiftDims; ++d) a[d] += xi[d] - c[d];
  }
  // Intra-normalisation, then signed square roots, then the whole to unit length.
  double total = 0.0;
  for (int w = 0; w < k; ++w) {
    double* a = &acc[static_cast<size_t>(w) * kSiftDims];
    double nrm = 0.0;
    for (int d = 0; d < kSiftDims; ++d) nrm += a[d] * a[d];
    nrm = std::sqrt(nrm);
    if (nrm <= 0.0) continue;
    for (int d = 0; d < kSiftDims; ++d) {
      const double u = a[d] / nrm;
      a[d] = std::copysign(std::sqrt(std::abs(u)), u);
      total += a[d] * a[d];
    }
  }
  if (total <= 0.0) return v;
  const double scale = 1.0 / std::sqrt(total);
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(acc[i] * scale);
  return v;
}

}  // namespace radmatch
