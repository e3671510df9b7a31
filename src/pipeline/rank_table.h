// The ranking as `radmatch rank` prints it on stdout: one tab-separated line a pair (score, F
// and H inliers, λ1, λ2, the two images), "nan" for what a pair has not.
#pragma once

#include <string>
#include <vector>

#include "pipeline/rank_pipeline.h"

namespace radmatch {

// With `header`, the column names first.
std::string ranking_tsv(const std::vector<RankRow>& rows, bool header);

}  // namespace radmatch
