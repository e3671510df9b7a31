// Ranking image pairs for structure-from-motion initialisation (`radmatch rank`): the seed
// score of Kukelova et al. 2015 §5.2.2 for many pairs. For every pair: F with distortion on all
// matches (loose threshold), then H with λ1, λ2 among the F inliers; the score is H inliers /
// F inliers, low for a pair with 3D structure (a good seed), near 1 for a plane or a rotation.
// Each image is read and its features detected once, on first use (ImageFeatures), and shared
// by all its pairs; pairs run on a pool of workers.
#pragma once

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/pairs_file.h"
#include "pipeline/feature_store.h"
#include "pipeline/pair_pipeline.h"

namespace radmatch {

// The pairs to rank, over distinct image paths (as given).
struct RankInput {
  std::vector<std::string> images;
  std::vector<std::pair<int, int>> pairs;  // indices into images
  // Each pair's position in the whole list when this is one shard of it (empty: the whole
  // list, pair k at k) and the whole list's length: rows keep them, so that shards merge into
  // the ranking of one run (merge_rankings).
  std::vector<int> positions;
  int total_pairs = 0;
  // With a shortlist: each pair's similarity of global descriptors (empty: not shortlisted).
  std::vector<double> similarity;
  // A fingerprint of the whole list (its pairs' paths in order), kept by shards: shards of
  // different lists (another shortlist, another order) are refused by merge_rankings.
  uint64_t list_hash = 0;

  // Every pair of `images` (in their order), or only those at most `window` apart (0: all).
  static RankInput all_pairs(const std::vector<std::string>& images, int window = 0);
  // The listed pairs (e.g. read_pairs_file), their images in order of first appearance.
  static RankInput listed_pairs(const std::vector<ImagePathPair>& pairs);
  // The given pairs of `images` (distinct paths; indices into them), in the order given.
  static RankInput chosen_pairs(const std::vector<std::string>& images, std::vector<std::pair<int, int>> pairs,
                                std::vector<double> similarity = {});
  // Shard k of n (1 ≤ k ≤ n): the pairs at positions k − 1, k − 1 + n, k − 1 + 2n, … of the
  // whole list (round robin, so shards get pairs of every part of the list); may be empty.
  RankInput shard(int k, int n) const;
  int position(int pair) const { return positions.empty() ? pair : positions[pair]; }
};

struct RankOptions {
  PairOptions pair;     // the front end and the estimation (F and H)
  int min_inliers = 50;  // pairs with fewer F inliers rank after the others
  int jobs = 0;          // pairs in parallel (0: the number of cores)
  bool feature_cache = true;  // false: every pair loads and detects afresh
  std::string disk_cache_dir;  // also keep features on disk here (empty: not)
  bool keep_outcomes = false;  // keep every pair's typed outcome in its row (for the reports)
  // The λ columns from an estimate of their own (RankRow::lambda_model): F and H once more on
  // the seed score's F inliers at `radmatch pair`'s thresholds (EstimateOptions' defaults),
  // with its model selection and λ checks. The seed score's F has the loose threshold it needs
  // to take in every match of the scene, and at 10 px its λ is pulled by the matches' errors:
  // on the distorted copies of the real pairs it printed barrsmith's λ1 0.054 off and could
  // not tell castle's (halves disagreeing); the tight estimate has both within 0.04. False: the
  // seed score's models' λ's. No effect without distortion (λ 0).
  bool lambda_estimate = true;
  // Called from the workers (serialised by the caller if needed).
  std::function<void(const std::string& error)> on_failure;      // a pair failed: its error
  std::function<void(int finished, int total)> on_progress;       // after every pair
  std::function<bool()> should_stop;  // checked before each pair: true starts no new pair
};

// One pair's line of the ranking.
struct RankRow {
  std::string image1, image2;  // as given
  bool scored = false;         // a finite score (else the failure tier)
  double score = NAN;          // H inliers / F inliers
  int f_inliers = 0, h_inliers = 0;
  // The lens's λ's (normalised units): the λ estimate's reported model's if determined, else its
  // other model's if determined, else NaN, "cannot tell" (RankOptions::lambda_estimate; without
  // it the seed score's F's, else H's).
  double lambda1 = NAN, lambda2 = NAN;
  std::string lambda_model;          // the model they come from ("F", "E", "H"); empty for NaN or pinhole
  double lambda_threshold_px = NAN;  // that model's inlier threshold
  double lambda_sigma1 = NAN, lambda_sigma2 = NAN;
  std::string lambda_reason;         // with NaN λ's: why they cannot be told
  int position = 0;            // in the whole pair list (RankInput::position)
  int total_pairs = 0;         // the whole list's length
  int min_inliers = 0;         // the tier's threshold it was ranked with
  double similarity = NAN;     // the shortlist's similarity of the two images (NaN: not shortlisted)
  uint64_t list_hash = 0;      // RankInput::list_hash of the list it was ranked in
  std::string error;           // why the pair failed (empty if it did not)
  std::optional<PairOutcome> outcome;  // the pair's result (RankOptions::keep_outcomes, and no error)
  int tier = 2;                // 0: scored with >= min_inliers F inliers, 1: other scored, 2: failed
};

struct RankTiming {
  int images = 0, pairs = 0, jobs = 0;
  double wall_ms = 0;
  double decode_ms = 0;        // loading images for the feature cache
  double shortlist_ms = 0;     // the shortlist's vocabulary, global descriptors and similarities (wall)
  double feature_ms = 0;       // detecting features (or reading them from the disk cache), once per image
  int disk_hits = 0;           // feature sets read from the disk cache
  double pair_ms = 0;          // the pairs' time, summed over workers
  double pair_feature_ms = 0;  // of which decoding, detecting or waiting for features
};

struct RankResult {
  std::vector<RankRow> rows;  // in ranking order: tier, then increasing score, then more F inliers, then input order
  RankTiming timing;
  bool interrupted = false;  // should_stop stopped it (rows of pairs not started are failures)
  bool any_scored() const;
};

// Throws IoError if the disk cache cannot be created; a failing pair is a failed row.
RankResult rank_pairs(const RankInput& input, const RankOptions& options);
// The same with the images' features from `store` (built with options.pair), which may already
// hold some (the shortlist's); options.feature_cache and disk_cache_dir are then the store's.
RankResult rank_pairs(const RankInput& input, const RankOptions& options, FeatureStore& store);

// The one place where a pair's outcome becomes its row: `outcome` is the pair's estimate
// (nullptr when it failed before one), `error` why it failed (empty if it did not); the
// outcome is moved into the row when `keep_outcome`; `lambda_estimate` is the λ columns' own
// estimate (RankOptions::lambda_estimate; nullptr: the outcome's models').
RankRow rank_row(const std::string& image1, const std::string& image2, PairOutcome* outcome, std::string error,
                 int min_inliers, bool keep_outcome, const TwoViewEstimate* lambda_estimate = nullptr);

// The λ estimate of a pair's outcome (RankOptions::lambda_estimate): `estimate`'s options at the
// default thresholds, auto model selection, no second-motion search, on the reported attempt's
// matches that are inliers of its F; none when the outcome has no distortion or no F, or when
// its F may be a chance fit (lambda_checks.h: the λ's are then its models', not determined).
std::optional<TwoViewEstimate> rank_lambda_estimate(const PairOutcome& outcome, const EstimateOptions& estimate);

// The ranking order: tier, then increasing score, then more F inliers, then position.
void sort_ranking(std::vector<RankRow>& rows);

// The rows of the shards of one pair list (RankInput::shard, each run with the same options)
// as one run would have ranked them. Throws InputError naming `sources[i]` (the shard each row
// came from) when the shards do not make one whole list: different list lengths or tier
// thresholds or list fingerprints, a position twice or out of range, or positions missing.
std::vector<RankRow> merge_rankings(std::vector<RankRow> rows, const std::vector<std::string>& sources);

}  // namespace radmatch
