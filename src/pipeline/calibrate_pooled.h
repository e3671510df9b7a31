// calibrate's λ from pairs instead of tracks (pooled_lambda.h: each pair its own model, one λ):
// with a chessboard in the views (CalibrateOptions::board), each view's board corners against
// the board's own grid, an H from the plane to the view (the corners are matched by their place
// on the board, where descriptors and correlation see only identical squares); and the fallback
// for a folder whose tracks do not determine λ, its verified neighbour pairs.
#pragma once

#include <string>
#include <vector>

#include "pipeline/calibrate.h"
#include "pipeline/pooled_lambda.h"

namespace radmatch {

// The pooled estimate as calibrate's result: λ, its σ and parts, halves, determined and why;
// `method` names it ("board", "pooled_pairs").
void apply_pooled(const PooledLambda& pooled, const std::string& method, CalibrateResult* result);

// The pooled estimate's options from calibrate's (threshold, σ limit, centre σ, λ bounds, seed).
PooledLambdaOptions pooled_options(const CalibrateOptions& options, double threshold_px);

// `calibrate` with CalibrateOptions::board: the board's corners in every view (views without the
// whole board are skipped, and say so), pooled over the views that have it.
// Throws as calibrate() does.
CalibrateResult calibrate_board(FrameSource& source, const std::string& input, const CalibrateOptions& options);

}  // namespace radmatch
