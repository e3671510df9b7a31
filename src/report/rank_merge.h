// `radmatch rank --merge`: the --json reports of the shards of one pair list, read and merged
// into the ranking one run would have made (pipeline/rank_pipeline.h's merge_rankings), each
// report following its row.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "pipeline/rank_pipeline.h"

namespace radmatch {

struct MergedRanking {
  std::vector<RankRow> rows;            // in the merged order, the first `top` (all for 0)
  std::vector<nlohmann::json> reports;  // their reports, in the same order
  bool any_scored = false;              // of all rows, before the cut to `top`
};

// Throws InputError naming the file that is not JSON, not a rank report (an array), or holds a
// malformed report; merge_rankings' refusals (shards of different lists).
MergedRanking merge_rank_reports(const std::vector<std::string>& files, int top);

}  // namespace radmatch
