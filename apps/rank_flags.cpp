#include "rank_flags.h"

#include <cstdio>

namespace radmatch::cli {

std::optional<std::pair<int, int>> parse_shard(const std::string& v) {
  int k = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(v.c_str(), "%d%c%d%c", &k, &slash, &n, &extra) != 3 || slash != '/' || k < 1 || n < 1 || k > n)
    return std::nullopt;
  return std::make_pair(k, n);
}

void add_rank_flags(CLI::App* cmd, RankCliOptions* o) {
  cmd->add_option("IMAGES", o->inputs, "Images and/or folders of images (every pair, or --window)");
  cmd->add_option("--pairs", o->pairs_file, "File with two image paths a line (like COLMAP's pair lists)");
  cmd->add_option("--shard", o->shard,
                  "K/N: rank only shard K of N of the pair list (every N-th pair from the K-th), for --merge")
      ->check([](const std::string& v) { return parse_shard(v) ? std::string() : "must be K/N with 1 <= K <= N"; });
  cmd->add_option("--merge", o->merge,
                  "Merge the --json reports of the shards of one pair list into the ranking of one run (no images)")
      ->expected(1, -1);
  cmd->add_option("--window", o->window, "Only pairs at most K apart in the sorted input order (video)")
      ->check(integer_range(1, 1000000));
  cmd->add_option("--shortlist", o->shortlist,
                  "Only each image's K most similar images (VLAD of its SIFT features; the symmetric union)")
      ->check(integer_range(1, 1000000));
  cmd->add_option("--shortlist-words", o->shortlist_words,
                  "With --shortlist: the VLAD vocabulary's size (k-means words trained on the collection)")
      ->check(integer_range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--shortlist-out", o->shortlist_out,
                  "With --shortlist: write the shortlisted pairs to FILE (a pairs file for --pairs) and rank nothing");
  cmd->add_option("--f-threshold", o->f_threshold, "F inlier threshold in pixels (loose)")
      ->check(finite_range(1e-3, 1e4))
      ->capture_default_str();
  cmd->add_option("--h-threshold", o->h_threshold, "H inlier threshold in pixels")
      ->check(finite_range(1e-3, 1e4))
      ->capture_default_str();
  cmd->add_flag("--pinhole", o->pinhole, "Score with F7/H4 (no distortion in the models), for comparison");
  cmd->add_flag("--no-lambda-estimate", o->no_lambda_estimate,
                "The lambda columns from the seed score's loose F (or its H) instead of an estimate at pair's "
                "thresholds (faster)");
  cmd->add_option("--distortion", o->distortion, "separate | shared (λ per image or one for both)")
      ->check(CLI::IsMember({"separate", "shared"}))
      ->capture_default_str();
  cmd->add_option("--min-inliers", o->min_inliers, "Pairs with fewer F inliers rank after all the others")
      ->check(integer_range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--top", o->top, "Print only the best K pairs")->check(integer_range(1, 100000000));
  cmd->add_flag("--header", o->header, "Print the column names first");
  cmd->add_option("--json", o->json, "Write the full reports (an array, in ranking order) to FILE");
  cmd->add_option("--jobs,-j", o->jobs, "Pairs worked on in parallel (default: the number of cores)")
      ->check(integer_range(1, 1024));
  cmd->add_flag("--no-feature-cache", o->no_feature_cache,
                "Detect features afresh for every pair (slower; for measuring the cache)");
  cmd->add_option("--cache", o->cache_dir,
                  "Also keep features on disk in DIR (created if missing), reused by later runs on the same files");
  cmd->add_flag("--timing", o->timing, "Print the time split (features, pairs) on stderr");
  cmd->add_option("--matcher", o->matcher, "ncc | sift | auto, as in `radmatch pair`")
      ->check(CLI::IsMember({"ncc", "sift", "auto"}))
      ->capture_default_str();
  cmd->add_option("--ncc-threshold", o->pair.ncc.threshold, "Minimum normalised cross-correlation")
      ->check(finite_range(-1.0, 1.0))
      ->capture_default_str();
  add_feature_caps(cmd, &o->pair);
  cmd->add_option("--ratio", o->pair.sift.ratio, "SIFT ratio test")->check(finite_range(0.1, 1.0))->capture_default_str();
  cmd->add_option("--confidence", o->pair.estimate.ransac.confidence, "RANSAC confidence")
      ->check(finite_range(0.5, 0.999999))
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->pair.estimate.ransac.max_iterations, "RANSAC iteration cap")
      ->check(integer_range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->pair.estimate.ransac.seed, "Random seed (the same for every pair)")->check(unsigned_64())->capture_default_str();
  cmd->add_option("--lambda-selection", o->lambda_selection, "ransac | voting")
      ->check(CLI::IsMember({"ransac", "voting"}))
      ->capture_default_str();
  cmd->add_option("--lambda-range", o->lambda_range, "Plausible λ range MIN,MAX (normalised units)")->capture_default_str();
  cmd->add_flag("--no-refine", o->no_refine, "Skip the LM refinement");
  cmd->add_option("--center", o->center,
                  "The images come from one camera with this distortion centre: X,Y in pixels, or its calibration "
                  "file (OpenCV camera_matrix, Kalibr/EuRoC intrinsics, COLMAP cameras.txt); taken as exact in "
                  "lambda's sigma. An image of another size than the calibration's fails its pairs")
      ->check(center_validator());
}

RankOptions to_rank_options(const RankCliOptions& o) {
  EstimateCliOptions ec;
  ec.est = o.pair.estimate;
  ec.model = "FH";
  ec.distortion = o.pinhole ? "none" : o.distortion;
  ec.lambda_selection = o.lambda_selection;
  ec.lambda_range = o.lambda_range;
  ec.no_refine = o.no_refine;
  // The seed score is F's and H's; a second motion's λ is no part of the ranking. (Set on the
  // CLI options: to_estimate_options sets EstimateOptions::second_motion from them.)
  ec.no_second_motion = true;
  RankOptions ro;
  PairOptions& po = ro.pair;
  po = o.pair;
  po.estimate = to_estimate_options(ec);
  po.estimate.threshold.f_px = o.f_threshold;
  po.estimate.threshold.h_px = o.h_threshold;
  // A pair with fewer matches than --min-inliers cannot rank among the seeds: not estimated.
  po.estimate.min_correspondences = o.min_inliers;
  po.estimate.ransac.f_min_inliers_of_interest = o.min_inliers;
  if (!o.center.empty()) {
    const GivenCenter g = parse_given_center(o.center);  // checked at parsing (center_validator)
    po.estimate.centers = {g.center, g.center};
    po.estimate.center_sizes = {g.size, g.size};
  }
  po.matcher = o.matcher == "ncc" ? MatcherKind::Ncc : o.matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;
  ro.min_inliers = o.min_inliers;
  ro.jobs = o.jobs;
  ro.feature_cache = !o.no_feature_cache;
  ro.disk_cache_dir = o.cache_dir;
  ro.keep_outcomes = !o.json.empty();
  ro.lambda_estimate = !o.no_lambda_estimate;
  return ro;
}

}  // namespace radmatch::cli
