#include "pipeline/shortlist.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "features/global_descriptor.h"

namespace radmatch {
namespace {

// body(i) for i in [0, n) on `threads` threads, one index at a time (results by index, so the
// order of the work does not matter).
template <class Body>
void for_each_index(int n, int threads, Body body) {
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i; (i = next++) < n;) body(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace

std::vector<std::pair<int, int>> top_k_union(const std::vector<double>& sim, const std::vector<bool>& valid, int k) {
  const int n = static_cast<int>(valid.size());
  std::set<std::pair<int, int>> pairs;
  std::vector<int> others;
  for (int i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    others.clear();
    for (int j = 0; j < n; ++j)
      if (j != i && valid[j]) others.push_back(j);
    const auto more_similar = [&](int a, int b) {
      const double sa = sim[static_cast<size_t>(i) * n + a], sb = sim[static_cast<size_t>(i) * n + b];
      return sa != sb ? sa > sb : a < b;
    };
    const int take = std::min<int>(k, static_cast<int>(others.size()));
    std::partial_sort(others.begin(), others.begin() + take, others.end(), more_similar);
    for (int m = 0; m < take; ++m) pairs.emplace(std::min(i, others[m]), std::max(i, others[m]));
  }
  return {pairs.begin(), pairs.end()};
}

Shortlist make_shortlist(const std::vector<std::string>& images, FeatureStore& store, const ShortlistOptions& o) {
  if (o.k < 1) throw std::invalid_argument("shortlist: K must be at least 1");
  const int n = static_cast<int>(images.size());
  const int threads = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Shortlist out;

  // Every image's RootSIFT descriptors (one image a thread: OpenCV's own loops off meanwhile).
  std::vector<cv::Mat> roots(n);
  std::vector<std::string> errors(n);
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  for_each_index(n, threads, [&](int i) {
    try {
      const SiftFeatures& f = store.get(images[i]).sift();
      if (f.desc.rows == 0) errors[i] = images[i] + ": no SIFT features, left out of the shortlist";
      else roots[i] = root_sift(f.desc);
    } catch (const std::exception& e) {
      errors[i] = std::string(e.what()) + " (left out of the shortlist)";
    }
  });
  cv::setNumThreads(cv_threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<bool> valid(n);
  int n_valid = 0;
  for (int i = 0; i < n; ++i) {
    valid[i] = errors[i].empty();
    n_valid += valid[i];
    if (!valid[i]) {
      out.left_out.push_back(i);
      if (o.on_failure) o.on_failure(errors[i]);
    }
  }
  out.matrix.assign(static_cast<size_t>(n) * n, NAN);
  if (n_valid < 2) return out;

  // The vocabulary's sample: the same share of every image, evenly spread over its descriptors.
  const int per_image = std::max(o.min_samples_per_image, (o.max_samples + n_valid - 1) / n_valid);
  cv::Mat samples(0, kSiftDims, CV_32F);
  for (int i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    const int m = roots[i].rows, take = std::min(m, per_image);
    for (int t = 0; t < take; ++t) samples.push_back(roots[i].row(static_cast<int>(int64_t(t) * m / take)));
  }
  VocabularyOptions vo;
  vo.words = o.words;
  vo.threads = threads;
  const VladVocabulary vocabulary = train_vocabulary(samples, vo);
  out.words = vocabulary.size();
  out.samples = samples.rows;

  std::vector<std::vector<float>> v(n);
  for_each_index(n, threads, [&](int i) {
    if (valid[i]) v[i] = vlad(roots[i], vocabulary);
    roots[i].release();
  });
  const int dims = vocabulary.size() * kSiftDims;
  // Each pair once (row i: j ≥ i), mirrored: the matrix is exactly symmetric.
  const auto cosines = [&] {
    for_each_index(n, threads, [&](int i) {
      if (!valid[i]) return;
      for (int j = i; j < n; ++j)
        if (valid[j])
          out.matrix[static_cast<size_t>(i) * n + j] = out.matrix[static_cast<size_t>(j) * n + i] =
              dot(v[i].data(), v[j].data(), dims);
    });
  };
  cosines();
  if (o.expansion > 0) {
    // α-weighted query expansion (Radenović, Tolias, Chum 2018): each VLAD plus its `expansion`
    // most similar ones weighted by similarity^α (α = 3), normalised, and the cosines again;
    // views that share a part of the scene through a common neighbour come closer.
    std::vector<std::vector<float>> expanded(n);
    for_each_index(n, threads, [&](int i) {
      if (!valid[i]) return;
      std::vector<int> others;
      for (int j = 0; j < n; ++j)
        if (j != i && valid[j]) others.push_back(j);
      const double* row = &out.matrix[static_cast<size_t>(i) * n];
      const int take = std::min<int>(o.expansion, static_cast<int>(others.size()));
      std::partial_sort(others.begin(), others.begin() + take, others.end(),
                        [&](int a, int b) { return row[a] != row[b] ? row[a] > row[b] : a < b; });
      std::vector<double> acc(v[i].begin(), v[i].end());
      for (int m = 0; m < take; ++m) {
        const double w = std::pow(std::max(row[others[m]], 0.0), 3.0);
        const std::vector<float>& vj = v[others[m]];
        for (int d = 0; d < dims; ++d) acc[d] += w * vj[d];
      }
      double nrm = 0.0;
      for (double x : acc) nrm += x * x;
      nrm = nrm > 0.0 ? 1.0 / std::sqrt(nrm) : 0.0;
      expanded[i].resize(dims);
      for (int d = 0; d < dims; ++d) expanded[i][d] = static_cast<float>(acc[d] * nrm);
    });
    v = std::move(expanded);
    cosines();
  }
  out.pairs = top_k_union(out.matrix, valid, o.k);
  for (const auto& [i, j] : out.pairs) out.similarity.push_back(out.matrix[static_cast<size_t>(i) * n + j]);
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

RankInput shortlisted_input(const std::vector<std::string>& images, const Shortlist& s, int window) {
  const int n = static_cast<int>(images.size());
  std::set<std::pair<int, int>> pairs(s.pairs.begin(), s.pairs.end());
  if (window > 0)
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n && j - i <= window; ++j) pairs.emplace(i, j);
  std::vector<double> similarity;
  for (const auto& [i, j] : pairs) similarity.push_back(s.matrix.empty() ? NAN : s.matrix[static_cast<size_t>(i) * n + j]);
  return RankInput::chosen_pairs(images, {pairs.begin(), pairs.end()}, std::move(similarity));
}

}  // namespace radmatch
