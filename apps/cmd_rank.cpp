// `radmatch rank`: flags (apps/rank_flags.h) → RankOptions, the ranking
// (src/pipeline/rank_pipeline.h), the TSV on stdout and the reports with --json.
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "cli_common.h"
#include "imaging/image_folder.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/pairs_file.h"
#include "io/paths.h"
#include "pipeline/rank_pipeline.h"
#include "pipeline/rank_table.h"
#include "pipeline/shortlist.h"
#include "progress.h"
#include "rank_flags.h"
#include "report/rank_merge.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

// The ranking's lines (TSV) and reports (--json).
void write_ranking(const std::vector<RankRow>& rows, const std::vector<nlohmann::json>& reports, bool header,
                   const std::string& json) {
  if (!json.empty()) write_file_atomically(json, nlohmann::json(reports).dump(2) + "\n");
  std::cout << ranking_tsv(rows, header) << std::flush;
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
  auto opt = std::make_shared<RankCliOptions>();
  add_rank_flags(cmd, opt.get());
  run = [opt]() -> int {
    if (!opt->merge.empty()) {
      if (!opt->inputs.empty() || !opt->pairs_file.empty() || !opt->shard.empty() || opt->shortlist)
        throw InputError("--merge: merges reports; give no images, --pairs, --shard or --shortlist with it");
      refuse_overwriting_input(opt->json, opt->merge, "--json " + opt->json);
      const MergedRanking merged = merge_rank_reports(opt->merge, opt->top);
      write_ranking(merged.rows, merged.reports, opt->header, opt->json);
      return merged.any_scored ? kOk : kNoModel;
    }
    RankOptions ro = to_rank_options(*opt);
    PairOptions& po = ro.pair;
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
        write_file_atomically(opt->shortlist_out,
                              pairs_file_text(images, input.pairs,
                                              " radmatch rank --shortlist " + std::to_string(opt->shortlist) + ": " +
                                                  std::to_string(input.pairs.size()) + " pairs of " +
                                                  std::to_string(images.size()) + " images"));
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
