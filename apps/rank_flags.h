// `radmatch rank`'s flags (apps/cmd_rank.cpp runs the command) and their conversion to the
// library's RankOptions.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli_common.h"
#include "pipeline/rank_pipeline.h"

namespace radmatch::cli {

struct RankCliOptions {
  std::vector<std::string> inputs, merge;
  std::string shard, shortlist_out;
  std::string pairs_file, json, cache_dir, matcher = "auto", distortion = "separate", lambda_range = "-2,1",
                                lambda_selection = "ransac";
  std::string center;  // one camera's distortion centre for every image: X,Y or a calibration file
  int window = 0, top = 0, min_inliers = 50, jobs = 0, shortlist = 0, shortlist_words = 64;
  bool header = false, pinhole = false, no_refine = false, no_feature_cache = false, timing = false,
       no_lambda_estimate = false;
  double f_threshold = 10.0, h_threshold = 3.0;
  PairOptions pair;
};

void add_rank_flags(CLI::App* cmd, RankCliOptions* options);
// The ranking's options: the estimate through to_estimate_options (model FH, no second motion).
RankOptions to_rank_options(const RankCliOptions& options);
// "K/N" with 1 ≤ K ≤ N.
std::optional<std::pair<int, int>> parse_shard(const std::string& text);

}  // namespace radmatch::cli
