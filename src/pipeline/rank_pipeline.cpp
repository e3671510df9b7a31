#include "pipeline/rank_pipeline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "io/errors.h"
#include "io/paths.h"

namespace radmatch {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Distinct paths, by their spelling, in order of first appearance.
struct ImageIndex {
  RankInput& input;
  std::map<std::string, int> index;
  int operator()(const std::string& path) {
    auto [it, fresh] = index.emplace(path, static_cast<int>(input.images.size()));
    if (fresh) input.images.push_back(path);
    return it->second;
  }
};

// One image, loaded and described on first use by whichever pair needs it first.
struct ImageSlot {
  std::once_flag once;
  std::unique_ptr<ImageFeatures> features;
  std::string error;
  double load_ms = 0.0;
};

class Ranker {
 public:
  Ranker(const RankInput& input, const RankOptions& options)
      : input_(input), options_(options), slots_(input.images.size()), rows_(input.pairs.size()) {
    for (auto& s : slots_) s = std::make_unique<ImageSlot>();
    if (!options.disk_cache_dir.empty()) disk_cache_ = std::make_unique<FeatureDiskCache>(options.disk_cache_dir);
  }

  RankResult run() {
    const auto wall0 = Clock::now();
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int n_pairs = static_cast<int>(input_.pairs.size());
    const int jobs = std::max(1, std::min(options_.jobs > 0 ? options_.jobs : cores, n_pairs));
    std::vector<std::thread> pool;
    for (int t = 1; t < jobs; ++t) pool.emplace_back([this] { work(); });
    work();
    for (auto& t : pool) t.join();

    RankResult result;
    result.interrupted = stopped_;
    for (int k = 0; k < n_pairs; ++k)
      if (!started_[k]) rows_[k] = rank_row(path(k, 0), path(k, 1), nullptr, "not started (interrupted)", options_.min_inliers, false);
    result.timing.wall_ms = ms_since(wall0);
    result.timing.images = static_cast<int>(slots_.size());
    result.timing.pairs = n_pairs;
    result.timing.jobs = jobs;
    result.timing.pair_ms = pair_ms_;
    result.timing.pair_feature_ms = pair_feature_ms_;
    for (const auto& s : slots_) {
      if (s->features) {
        result.timing.feature_ms += s->features->detect_ms();
        result.timing.disk_hits += s->features->disk_hits();
      }
      result.timing.decode_ms += s->load_ms;
    }
    result.rows = std::move(rows_);
    for (int k = 0; k < n_pairs; ++k) {
      result.rows[k].position = input_.position(k);
      result.rows[k].total_pairs = input_.total_pairs > 0 ? input_.total_pairs : n_pairs;
    }
    sort_ranking(result.rows);
    return result;
  }

 private:
  const std::string& path(int pair, int side) const {
    const auto& [i, j] = input_.pairs[pair];
    return input_.images[side == 0 ? i : j];
  }

  const ImageFeatures* features_of(int image) {
    ImageSlot& s = *slots_[image];
    std::call_once(s.once, [&] {
      const auto t0 = Clock::now();
      try {
        LoadedImage im = load_image(input_.images[image]);
        im.colour.release();  // only the grey image is worked on; many images stay in memory
        s.features = std::make_unique<ImageFeatures>(std::move(im), options_.pair, disk_cache_.get());
      } catch (const std::exception& e) {
        s.error = e.what();
      }
      s.load_ms = ms_since(t0);
    });
    if (!s.error.empty()) throw InputError(s.error);
    return s.features.get();
  }

  // The pair's estimate; adds its time in feature detection (or waiting for it) to `feature_ms`.
  PairOutcome estimate(int k, double& feature_ms) {
    const auto [i, j] = input_.pairs[k];
    const std::string &p1 = path(k, 0), &p2 = path(k, 1);
    if (i == j || same_file(p1, p2))
      throw InputError(p1 + " and " + p2 + ": the same file twice, there is no motion to estimate");
    PairOutcome out;
    if (!options_.feature_cache) {
      const auto d0 = Clock::now();
      LoadedImage im1 = load_image(p1), im2 = load_image(p2);
      feature_ms += ms_since(d0);
      out = match_pair(im1, im2, options_.pair);
    } else {
      const ImageFeatures* a = features_of(i);
      const ImageFeatures* b = features_of(j);
      out = match_pair(*a, *b, options_.pair);
    }
    feature_ms += out.result.detect_ms;
    for (const auto& a : out.abandoned) feature_ms += a.detect_ms;
    return out;
  }

  void work() {
    const int n = static_cast<int>(rows_.size());
    for (int k; (k = next_++) < n;) {
      if (options_.should_stop && options_.should_stop()) {
        stopped_ = true;
        break;
      }
      started_[k] = true;
      const auto t0 = Clock::now();
      double feature_ms = 0.0;
      RankRow& row = rows_[k];
      try {
        PairOutcome out = estimate(k, feature_ms);
        row = rank_row(path(k, 0), path(k, 1), &out, "", options_.min_inliers, options_.keep_outcomes);
      } catch (const std::exception& e) {
        row = rank_row(path(k, 0), path(k, 1), nullptr, e.what(), options_.min_inliers, false);
      }
      if (!row.error.empty() && options_.on_failure) options_.on_failure(row.error);
      {
        std::lock_guard lock(mutex_);
        pair_ms_ += ms_since(t0);
        pair_feature_ms_ += feature_ms;
      }
      if (options_.on_progress) options_.on_progress(++finished_, n);
    }
  }

  const RankInput& input_;
  const RankOptions& options_;
  std::unique_ptr<FeatureDiskCache> disk_cache_;
  std::vector<std::unique_ptr<ImageSlot>> slots_;
  std::vector<RankRow> rows_;
  std::unique_ptr<std::atomic<bool>[]> started_ = std::make_unique<std::atomic<bool>[]>(rows_.size());
  std::atomic<int> next_{0}, finished_{0};
  std::atomic<bool> stopped_{false};
  std::mutex mutex_;  // guards the two sums below
  double pair_ms_ = 0.0, pair_feature_ms_ = 0.0;
};

}  // namespace

RankInput RankInput::all_pairs(const std::vector<std::string>& images, int window) {
  RankInput in;
  ImageIndex index{in, {}};
  std::vector<int> ids;
  for (const auto& p : images) ids.push_back(index(p));
  const int n = static_cast<int>(ids.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n && (!window || j - i <= window); ++j) in.pairs.emplace_back(ids[i], ids[j]);
  return in;
}

RankInput RankInput::shard(int k, int n) const {
  RankInput out;
  ImageIndex index{out, {}};
  const int total = static_cast<int>(pairs.size());
  for (int p = k - 1; p >= 0 && p < total; p += n) {
    out.pairs.emplace_back(index(images[pairs[p].first]), index(images[pairs[p].second]));
    out.positions.push_back(position(p));
  }
  out.total_pairs = total_pairs > 0 ? total_pairs : total;
  return out;
}

RankInput RankInput::listed_pairs(const std::vector<ImagePathPair>& pairs) {
  RankInput in;
  ImageIndex index{in, {}};
  for (const auto& [a, b] : pairs) {
    const int i = index(a);
    in.pairs.emplace_back(i, index(b));
  }
  return in;
}

bool RankResult::any_scored() const {
  return std::any_of(rows.begin(), rows.end(), [](const RankRow& r) { return r.scored; });
}

RankRow rank_row(const std::string& image1, const std::string& image2, PairOutcome* outcome, std::string error,
                 int min_inliers, bool keep_outcome) {
  RankRow r;
  r.image1 = image1;
  r.image2 = image2;
  r.error = std::move(error);
  if (outcome && r.error.empty()) {
    const TwoViewEstimate& est = outcome->estimate();
    const ModelEstimate* f = est.model(ModelKind::F);
    if (!f) {
      r.error = image1 + " and " + image2 + ": no F: " + est.failure;
    } else {
      const ModelEstimate* h = est.model(ModelKind::H);
      r.f_inliers = f->inliers;
      r.h_inliers = h ? h->inliers : 0;
      r.score = est.seed_score.value_or(r.f_inliers ? static_cast<double>(r.h_inliers) / r.f_inliers : NAN);
      r.scored = std::isfinite(r.score);
      // The lens's λ's, only as measured: F's when determined, else H's (an F of a plane is
      // degenerate, its H is not), else "cannot tell" (NaN); the pinhole models' are 0.
      for (const ModelEstimate* m : {f, h}) {
        if (!m || !m->lambda_certainty.determined) continue;
        r.lambda1 = est.distortion == DistortionMode::None ? 0.0 : m->lambda1;
        r.lambda2 = est.distortion == DistortionMode::None ? 0.0 : m->lambda2;
        break;
      }
      if (keep_outcome) r.outcome = std::move(*outcome);
    }
  }
  if (!r.error.empty()) r.scored = false;
  r.min_inliers = min_inliers;
  r.tier = !r.scored ? 2 : r.f_inliers >= min_inliers ? 0 : 1;
  return r;
}

void sort_ranking(std::vector<RankRow>& rows) {
  std::sort(rows.begin(), rows.end(), [](const RankRow& a, const RankRow& b) {
    if (a.tier != b.tier) return a.tier < b.tier;
    if (a.scored && a.score != b.score) return a.score < b.score;
    if (a.f_inliers != b.f_inliers) return a.f_inliers > b.f_inliers;
    return a.position < b.position;
  });
}

std::vector<RankRow> merge_rankings(std::vector<RankRow> rows, const std::vector<std::string>& sources) {
  if (rows.empty()) return rows;
  const int total = rows[0].total_pairs, min_inliers = rows[0].min_inliers;
  std::vector<int> seen(std::max(total, 0), -1);
  for (size_t i = 0; i < rows.size(); ++i) {
    const RankRow& r = rows[i];
    const std::string& from = sources.at(i);
    if (r.total_pairs != total)
      throw InputError(from + ": a ranking of " + std::to_string(r.total_pairs) + " pairs, the others of " +
                       std::to_string(total) + ": not shards of one list");
    if (r.min_inliers != min_inliers)
      throw InputError(from + ": ranked with --min-inliers " + std::to_string(r.min_inliers) + ", the others with " +
                       std::to_string(min_inliers));
    if (r.position < 0 || r.position >= total)
      throw InputError(from + ": pair position " + std::to_string(r.position) + " outside the list of " +
                       std::to_string(total));
    if (seen[r.position] >= 0)
      throw InputError(from + ": pair " + std::to_string(r.position + 1) + " (" + r.image1 + ", " + r.image2 +
                       ") is also in " + sources.at(seen[r.position]));
    seen[r.position] = static_cast<int>(i);
  }
  const auto missing = std::find(seen.begin(), seen.end(), -1);
  if (missing != seen.end())
    throw InputError(std::to_string(std::count(seen.begin(), seen.end(), -1)) + " of " + std::to_string(total) +
                     " pairs are in none of the rankings (the first: pair " +
                     std::to_string(missing - seen.begin() + 1) + "): a shard is missing");
  sort_ranking(rows);
  return rows;
}

RankResult rank_pairs(const RankInput& input, const RankOptions& options) { return Ranker(input, options).run(); }

}  // namespace radmatch
