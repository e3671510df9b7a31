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
#include "pipeline/lambda_checks.h"
#include "robust/ransac.h"
#include "solvers/registry.h"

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

// FNV-1a over the list's pairs of paths, in order.
uint64_t list_fingerprint(const RankInput& in) {
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const std::string& text, char end) {
    for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    h = (h ^ static_cast<unsigned char>(end)) * 1099511628211ull;
  };
  for (const auto& [i, j] : in.pairs) {
    add(in.images[i], '\t');
    add(in.images[j], '\n');
  }
  return h;
}

class Ranker {
 public:
  Ranker(const RankInput& input, const RankOptions& options, FeatureStore& store)
      : input_(input), options_(options), store_(store), rows_(input.pairs.size()) {}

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
    result.timing.images = std::max(static_cast<int>(input_.images.size()), store_.size());
    result.timing.pairs = n_pairs;
    result.timing.jobs = jobs;
    result.timing.pair_ms = pair_ms_;
    result.timing.pair_feature_ms = pair_feature_ms_;
    result.timing.feature_ms = store_.feature_ms();
    result.timing.disk_hits = store_.disk_hits();
    result.timing.decode_ms = store_.decode_ms();
    result.rows = std::move(rows_);
    for (int k = 0; k < n_pairs; ++k) {
      RankRow& r = result.rows[k];
      r.position = input_.position(k);
      r.total_pairs = input_.total_pairs > 0 ? input_.total_pairs : n_pairs;
      r.list_hash = input_.list_hash;
      if (!input_.similarity.empty()) r.similarity = input_.similarity[k];
    }
    sort_ranking(result.rows);
    return result;
  }

 private:
  const std::string& path(int pair, int side) const {
    const auto& [i, j] = input_.pairs[pair];
    return input_.images[side == 0 ? i : j];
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
      out = match_pair(store_.get(p1), store_.get(p2), options_.pair);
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
        const std::optional<TwoViewEstimate> lens =
            options_.lambda_estimate ? rank_lambda_estimate(out, options_.pair.estimate) : std::nullopt;
        row = rank_row(path(k, 0), path(k, 1), &out, "", options_.min_inliers, options_.keep_outcomes,
                       lens ? &*lens : nullptr);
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
  FeatureStore& store_;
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
  in.list_hash = list_fingerprint(in);
  return in;
}

RankInput RankInput::chosen_pairs(const std::vector<std::string>& images, std::vector<std::pair<int, int>> pairs,
                                  std::vector<double> similarity) {
  RankInput in;
  in.images = images;
  in.pairs = std::move(pairs);
  in.similarity = std::move(similarity);
  in.list_hash = list_fingerprint(in);
  return in;
}

RankInput RankInput::shard(int k, int n) const {
  RankInput out;
  ImageIndex index{out, {}};
  const int total = static_cast<int>(pairs.size());
  for (int p = k - 1; p >= 0 && p < total; p += n) {
    out.pairs.emplace_back(index(images[pairs[p].first]), index(images[pairs[p].second]));
    out.positions.push_back(position(p));
    if (!similarity.empty()) out.similarity.push_back(similarity[p]);
  }
  out.total_pairs = total_pairs > 0 ? total_pairs : total;
  out.list_hash = list_hash;
  return out;
}

RankInput RankInput::listed_pairs(const std::vector<ImagePathPair>& pairs) {
  RankInput in;
  ImageIndex index{in, {}};
  for (const auto& [a, b] : pairs) {
    const int i = index(a);
    in.pairs.emplace_back(i, index(b));
  }
  in.list_hash = list_fingerprint(in);
  return in;
}

bool RankResult::any_scored() const {
  return std::any_of(rows.begin(), rows.end(), [](const RankRow& r) { return r.scored; });
}

std::optional<TwoViewEstimate> rank_lambda_estimate(const PairOutcome& outcome, const EstimateOptions& estimate) {
  const TwoViewEstimate& est = outcome.estimate();
  const ModelEstimate* f = est.model(ModelKind::F);
  if (est.distortion == DistortionMode::None || !f || est.images.size() != 2) return std::nullopt;
  // Not after a seed-score F that may be a chance fit (lambda_doubt's test): at the tighter
  // threshold the inlier share is no larger, so the tight F would be in doubt too, after a
  // search to the iteration cap (H-BruggeTower_separate: 43 of 174 F inliers at 10 px, 10,000
  // samples; the λ estimate doubled the pair's estimation time for "cannot tell").
  const SolverInfo* generator = find_solver(f->solver);
  if (generator &&
      possible_chance_fit(f->inliers, static_cast<int>(est.matches.size()), generator->sample_size, f->iterations))
    return std::nullopt;
  EstimateOptions o = estimate;
  o.threshold = EstimateOptions{}.threshold;
  o.model = ModelRequest::Auto;
  o.second_motion = false;
  // On the seed score's F inliers: at its loose threshold they hold the tight inliers and fewer
  // of the outliers, so the search is shorter (distorted real pairs: 4 % of the pair's time
  // instead of 12 % on all matches) and determines λ on more pairs (5 of 11 instead of 4).
  const EstimateInput all = estimate_input(outcome.result, est.images[0], est.images[1]);
  EstimateInput in;
  in.image1 = all.image1;
  in.image2 = all.image2;
  for (int i : f->inlier_indices) {
    in.x1.push_back(all.x1[i]);
    in.x2.push_back(all.x2[i]);
    in.scores.push_back(all.scores[i]);
  }
  return estimate_two_view(in, o);
}

RankRow rank_row(const std::string& image1, const std::string& image2, PairOutcome* outcome, std::string error,
                 int min_inliers, bool keep_outcome, const TwoViewEstimate* lambda_estimate) {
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
      // The lens's λ's, only as measured: the λ estimate's reported model's when determined,
      // else its other model's; without one, the seed score's F's, else H's (an F of a plane is
      // degenerate, its H is not); else "cannot tell" (NaN). The pinhole models' are 0.
      if (est.distortion == DistortionMode::None) {
        r.lambda1 = r.lambda2 = 0.0;
      } else {
        const TwoViewEstimate& by = lambda_estimate ? *lambda_estimate : est;
        std::vector<ModelKind> order{ModelKind::F, ModelKind::H};
        if (lambda_estimate && by.reported_kind() == ModelKind::H) std::swap(order[0], order[1]);
        for (ModelKind kind : order) {
          const ModelEstimate* m = by.model(kind);
          if (!m) continue;
          if (!m->lambda_certainty.determined) {
            if (r.lambda_reason.empty())
              r.lambda_reason = std::string(by.kind_name(kind)) + ": " + m->lambda_certainty.reason;
            continue;
          }
          r.lambda1 = m->lambda1;
          r.lambda2 = m->lambda2;
          r.lambda_model = by.kind_name(kind);
          r.lambda_threshold_px = m->threshold_px;
          if (const auto& sd = m->lambda_certainty.sigma) r.lambda_sigma1 = sd->x(), r.lambda_sigma2 = sd->y();
          r.lambda_reason.clear();
          break;
        }
        if (r.lambda_model.empty() && r.lambda_reason.empty())
          r.lambda_reason = lambda_estimate && !lambda_estimate->found
                                ? "no model at the default thresholds: " + lambda_estimate->failure
                                : "no model determines lambda";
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
    if (r.list_hash != rows[0].list_hash)
      throw InputError(from + ": a shard of another pair list than " + sources.at(0) +
                       " (another shortlist, pairs file or image order)");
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

RankResult rank_pairs(const RankInput& input, const RankOptions& options) {
  FeatureStore store(input.images, options.pair, options.disk_cache_dir);
  return rank_pairs(input, options, store);
}

RankResult rank_pairs(const RankInput& input, const RankOptions& options, FeatureStore& store) {
  return Ranker(input, options, store).run();
}

}  // namespace radmatch
