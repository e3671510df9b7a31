// `radmatch rank`: flags → RankOptions, the ranking (src/pipeline/rank_pipeline.h), the TSV on
// stdout and the reports with --json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli_common.h"
#include "imaging/image_file.h"
#include "imaging/image_folder.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/rank_pipeline.h"
#include "pipeline/shortlist.h"
#include "progress.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// "K/N" with 1 ≤ K ≤ N.
std::optional<std::pair<int, int>> parse_shard(const std::string& v) {
  int k = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(v.c_str(), "%d%c%d%c", &k, &slash, &n, &extra) != 3 || slash != '/' || k < 1 || n < 1 || k > n)
    return std::nullopt;
  return std::make_pair(k, n);
}

// The ranking's lines (TSV) and reports (--json).
void write_ranking(const std::vector<RankRow>& rows, const std::vector<nlohmann::json>& reports, bool header,
                   const std::string& json) {
  std::string text;
  if (header) text += "score\tf_inliers\th_inliers\tlambda1\tlambda2\timage1\timage2\n";
  for (const RankRow& r : rows)
    text += fmt(r.score, "%.4f") + "\t" + std::to_string(r.f_inliers) + "\t" + std::to_string(r.h_inliers) + "\t" +
            fmt(r.lambda1, "%.5f") + "\t" + fmt(r.lambda2, "%.5f") + "\t" + r.image1 + "\t" + r.image2 + "\n";
  if (!json.empty()) write_file_atomically(json, nlohmann::json(reports).dump(2) + "\n");
  std::cout << text << std::flush;
}

// rank --merge: the shards' reports, as one run would have ranked them.
int merge_shards(const std::vector<std::string>& files, int top, bool header, const std::string& json) {
  std::vector<RankRow> rows;
  std::vector<std::string> sources;
  std::vector<nlohmann::json> reports;
  for (const std::string& f : files) {
    nlohmann::json a;
    const std::vector<unsigned char> bytes = imaging::read_file_bytes(f);
    try {
      a = nlohmann::json::parse(bytes.begin(), bytes.end());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(f + ": not JSON (" + e.what() + ")");
    }
    if (!a.is_array()) throw InputError(f + ": not a rank --json report (an array)");
    for (const auto& report : a) {
      rows.push_back(rank_row_from_json(report, f));
      sources.push_back(f);
      reports.push_back(report);
    }
  }
  std::vector<RankRow> merged = merge_rankings(rows, sources);
  // Reports follow their rows into the merged order (positions are unique once merged).
  std::map<int, const nlohmann::json*> by_position;
  for (size_t i = 0; i < rows.size(); ++i) by_position[rows[i].position] = &reports[i];
  const bool any_scored = std::any_of(merged.begin(), merged.end(), [](const RankRow& r) { return r.scored; });
  if (top > 0 && static_cast<int>(merged.size()) > top) merged.resize(top);
  std::vector<nlohmann::json> ordered;
  for (const RankRow& r : merged) ordered.push_back(*by_position.at(r.position));
  write_ranking(merged, ordered, header, json);
  return any_scored ? kOk : kNoModel;
}

void print_timing(const RankTiming& t) {
  char line[512];
  std::snprintf(line, sizeof line,
                "timing: %d images, %d pairs, %d jobs: wall %.1f ms; decode %.1f ms; features %.1f ms (%d "
                "sets read from the disk cache); shortlist %.1f ms; pairs %.1f ms, of which %.1f ms decoding, "
                "detecting or waiting for features and %.1f ms matching and estimating (times summed over jobs)\n",
                t.images, t.pairs, t.jobs, t.wall_ms, t.decode_ms, t.feature_ms, t.disk_hits, t.shortlist_ms,
                t.pair_ms, t.pair_feature_ms, t.pair_ms - t.pair_feature_ms);
  std::cerr << line;
}

}  // namespace

void add_rank_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("rank", "Rank image pairs by seed score (H inliers / F inliers) for SfM initialisation");
  struct Options {
    std::vector<std::string> inputs, merge;
    std::string shard, shortlist_out;
    std::string pairs_file, json, cache_dir, matcher = "auto", distortion = "separate", lambda_range = "-2,1",
                                  lambda_selection = "ransac";
    int window = 0, top = 0, min_inliers = 50, jobs = 0, shortlist = 0, shortlist_words = 64;
    bool header = false, pinhole = false, no_refine = false, no_feature_cache = false, timing = false,
         no_lambda_estimate = false;
    double f_threshold = 10.0, h_threshold = 3.0;
    PairOptions pair;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("IMAGES", opt->inputs, "Images and/or folders of images (every pair, or --window)");
  cmd->add_option("--pairs", opt->pairs_file, "File with two image paths a line (like COLMAP's pair lists)");
  cmd->add_option("--shard", opt->shard,
                  "K/N: rank only shard K of N of the pair list (every N-th pair from the K-th), for --merge")
      ->check([](const std::string& v) { return parse_shard(v) ? std::string() : "must be K/N with 1 <= K <= N"; });
  cmd->add_option("--merge", opt->merge,
                  "Merge the --json reports of the shards of one pair list into the ranking of one run (no images)")
      ->expected(1, -1);
  cmd->add_option("--window", opt->window, "Only pairs at most K apart in the sorted input order (video)")
      ->check(integer_range(1, 1000000));
  cmd->add_option("--shortlist", opt->shortlist,
                  "Only each image's K most similar images (VLAD of its SIFT features; the symmetric union)")
      ->check(integer_range(1, 1000000));
  cmd->add_option("--shortlist-words", opt->shortlist_words,
                  "With --shortlist: the VLAD vocabulary's size (k-means words trained on the collection)")
      ->check(integer_range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--shortlist-out", opt->shortlist_out,
                  "With --shortlist: write the shortlisted pairs to FILE (a pairs file for --pairs) and rank nothing");
  cmd->add_option("--f-threshold", opt->f_threshold, "F inlier threshold in pixels (loose)")
      ->check(finite_range(1e-3, 1e4))
      ->capture_default_str();
  cmd->add_option("--h-threshold", opt->h_threshold, "H inlier threshold in pixels")
      ->check(finite_range(1e-3, 1e4))
      ->capture_default_str();
  cmd->add_flag("--pinhole", opt->pinhole, "Score with F7/H4 (no distortion in the models), for comparison");
  cmd->add_flag("--no-lambda-estimate", opt->no_lambda_estimate,
                "The lambda columns from the seed score's loose F (or its H) instead of an estimate at pair's "
                "thresholds (faster)");
  cmd->add_option("--distortion", opt->distortion, "separate | shared (λ per image or one for both)")
      ->check(CLI::IsMember({"separate", "shared"}))
      ->capture_default_str();
  cmd->add_option("--min-inliers", opt->min_inliers, "Pairs with fewer F inliers rank after all the others")
      ->check(integer_range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--top", opt->top, "Print only the best K pairs")->check(integer_range(1, 100000000));
  cmd->add_flag("--header", opt->header, "Print the column names first");
  cmd->add_option("--json", opt->json, "Write the full reports (an array, in ranking order) to FILE");
  cmd->add_option("--jobs,-j", opt->jobs, "Pairs worked on in parallel (default: the number of cores)")
      ->check(integer_range(1, 1024));
  cmd->add_flag("--no-feature-cache", opt->no_feature_cache,
                "Detect features afresh for every pair (slower; for measuring the cache)");
  cmd->add_option("--cache", opt->cache_dir,
                  "Also keep features on disk in DIR (created if missing), reused by later runs on the same files");
  cmd->add_flag("--timing", opt->timing, "Print the time split (features, pairs) on stderr");
  cmd->add_option("--matcher", opt->matcher, "ncc | sift | auto, as in `radmatch pair`")
      ->check(CLI::IsMember({"ncc", "sift", "auto"}))
      ->capture_default_str();
  cmd->add_option("--ncc-threshold", opt->pair.ncc.threshold, "Minimum normalised cross-correlation")
      ->check(finite_range(-1.0, 1.0))
      ->capture_default_str();
  add_feature_caps(cmd, &opt->pair);
  cmd->add_option("--ratio", opt->pair.sift.ratio, "SIFT ratio test")->check(finite_range(0.1, 1.0))->capture_default_str();
  cmd->add_option("--confidence", opt->pair.estimate.ransac.confidence, "RANSAC confidence")
      ->check(finite_range(0.5, 0.999999))
      ->capture_default_str();
  cmd->add_option("--max-iterations", opt->pair.estimate.ransac.max_iterations, "RANSAC iteration cap")
      ->check(integer_range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", opt->pair.estimate.ransac.seed, "Random seed (the same for every pair)")->check(unsigned_64())->capture_default_str();
  cmd->add_option("--lambda-selection", opt->lambda_selection, "ransac | voting")
      ->check(CLI::IsMember({"ransac", "voting"}))
      ->capture_default_str();
  cmd->add_option("--lambda-range", opt->lambda_range, "Plausible λ range MIN,MAX (normalised units)")->capture_default_str();
  cmd->add_flag("--no-refine", opt->no_refine, "Skip the LM refinement");

  run = [opt]() -> int {
    if (!opt->merge.empty()) {
      if (!opt->inputs.empty() || !opt->pairs_file.empty() || !opt->shard.empty() || opt->shortlist)
        throw InputError("--merge: merges reports; give no images, --pairs, --shard or --shortlist with it");
      refuse_overwriting_input(opt->json, opt->merge, "--json " + opt->json);
      return merge_shards(opt->merge, opt->top, opt->header, opt->json);
    }
    // Options → RankOptions (the estimate through the shared helper).
    EstimateCliOptions ec;
    ec.est = opt->pair.estimate;
    ec.model = "FH";
    ec.distortion = opt->pinhole ? "none" : opt->distortion;
    ec.lambda_selection = opt->lambda_selection;
    ec.lambda_range = opt->lambda_range;
    ec.no_refine = opt->no_refine;
    // The seed score is F's and H's; a second motion's λ is no part of the ranking. (Set on the
    // CLI options: to_estimate_options sets EstimateOptions::second_motion from them.)
    ec.no_second_motion = true;
    RankOptions ro;
    PairOptions& po = ro.pair;
    po = opt->pair;
    po.estimate = to_estimate_options(ec);
    po.estimate.threshold.f_px = opt->f_threshold;
    po.estimate.threshold.h_px = opt->h_threshold;
    // A pair with fewer matches than --min-inliers cannot rank among the seeds: not estimated.
    po.estimate.min_correspondences = opt->min_inliers;
    po.estimate.ransac.f_min_inliers_of_interest = opt->min_inliers;
    po.matcher = opt->matcher == "ncc" ? MatcherKind::Ncc : opt->matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;
    ro.min_inliers = opt->min_inliers;
    ro.jobs = opt->jobs;
    ro.feature_cache = !opt->no_feature_cache;
    ro.disk_cache_dir = opt->cache_dir;
    ro.keep_outcomes = !opt->json.empty();
    ro.lambda_estimate = !opt->no_lambda_estimate;

    // The images and the pairs.
    if (!opt->pairs_file.empty() && (!opt->inputs.empty() || opt->window || opt->shortlist))
      throw InputError("--pairs: give either a pairs file or images (with --window or --shortlist), not both");
    if (!opt->shortlist_out.empty() && !opt->shortlist) throw InputError("--shortlist-out: needs --shortlist K");
    if (!opt->shortlist_out.empty() && !opt->shard.empty())
      throw InputError("--shortlist-out: writes the whole list; give --shard to the runs that rank it (--pairs)");
    if (!opt->cache_dir.empty() && opt->no_feature_cache)
      throw InputError("--cache: cannot be combined with --no-feature-cache");
    if (opt->shortlist && opt->no_feature_cache)
      throw InputError("--shortlist: keeps every image's features; cannot be combined with --no-feature-cache");
    RankInput input;
    std::vector<std::string> inputs;
    if (!opt->pairs_file.empty()) {
      input = RankInput::listed_pairs(read_pairs_file(opt->pairs_file));
      inputs = input.images;
      inputs.push_back(opt->pairs_file);
    } else {
      inputs = imaging::expand_image_inputs(opt->inputs);
      if (inputs.size() < 2) throw InputError("rank: needs at least two images (or --pairs FILE)");
      if (!opt->shortlist) input = RankInput::all_pairs(inputs, opt->window);
    }
    refuse_overwriting_input(opt->json, inputs, "--json " + opt->json);
    refuse_overwriting_input(opt->shortlist_out, inputs, "--shortlist-out " + opt->shortlist_out);
    // One store for the shortlist and the pairs: features detected once, for both.
    FeatureStore store(opt->pairs_file.empty() ? inputs : input.images, po, ro.feature_cache ? ro.disk_cache_dir : "");
    ProgressBar progress("rank");
    ro.on_failure = [&](const std::string& error) { progress.print_line("radmatch: rank: " + error); };
    double shortlist_ms = 0.0;
    if (opt->shortlist) {
      // Distinct paths in order (a folder and a file in it given twice are one image).
      std::vector<std::string> images;
      std::set<std::string> seen;
      for (const std::string& p : inputs)
        if (seen.insert(p).second) images.push_back(p);
      ShortlistOptions so;
      so.k = opt->shortlist;
      so.words = opt->shortlist_words;
      so.jobs = opt->jobs;
      so.on_failure = ro.on_failure;
      const Shortlist sl = make_shortlist(images, store, so);
      shortlist_ms = sl.ms;
      input = shortlisted_input(images, sl, opt->window);
      if (!opt->shortlist_out.empty()) {
        std::string text = "# radmatch rank --shortlist " + std::to_string(opt->shortlist) + ": " +
                           std::to_string(input.pairs.size()) + " pairs of " + std::to_string(images.size()) +
                           " images\n";
        for (const auto& [i, j] : input.pairs) text += images[i] + "\t" + images[j] + "\n";
        write_file_atomically(opt->shortlist_out, text);
        progress.finish();
        if (opt->timing) {
          RankTiming t;
          t.images = store.size();
          t.decode_ms = store.decode_ms();
          t.feature_ms = store.feature_ms();
          t.disk_hits = store.disk_hits();
          t.shortlist_ms = sl.ms;
          print_timing(t);
        }
        return input.pairs.empty() ? kNoModel : kOk;
      }
      if (input.pairs.empty()) throw InputError("--shortlist: no pairs (fewer than two images have SIFT features)");
    }
    if (input.pairs.empty()) throw InputError(opt->pairs_file + ": no pairs");
    if (!opt->shard.empty()) {
      const auto [k, n] = *parse_shard(opt->shard);
      input = input.shard(k, n);
    }

    ro.on_progress = [&](int finished, int total) { progress.update(finished, total); };
    RankResult result = input.pairs.empty() ? RankResult{} : rank_pairs(input, ro, store);  // an empty shard
    result.timing.shortlist_ms = shortlist_ms;
    progress.finish();

    const bool any_scored = result.any_scored();
    if (opt->top > 0 && static_cast<int>(result.rows.size()) > opt->top) result.rows.resize(opt->top);
    std::vector<nlohmann::json> reports;
    if (!opt->json.empty())
      for (const RankRow& r : result.rows) reports.push_back(rank_row_json(r));
    write_ranking(result.rows, reports, opt->header, opt->json);
    if (opt->timing) print_timing(result.timing);
    // A shard with no pairs (more shards than pairs) is not a failure of the run.
    return any_scored || input.pairs.empty() ? kOk : kNoModel;
  };
}

}  // namespace radmatch::cli
