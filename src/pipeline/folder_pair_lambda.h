// The pair estimator behind `radmatch undistort --estimate`: the feature front end and the
// two-view estimate of `radmatch pair` (pair_pipeline.h) with one λ shared by both images,
// as for a folder shot with one lens. λ of the selected model (F, or H for a rotation or a
// plane), else of F.
#pragma once

#include <functional>
#include <string>

#include "pipeline/folder_lambda.h"
#include "pipeline/pair_pipeline.h"

namespace radmatch {

// Called with "IMAGE1 IMAGE2: why" for each pair that gave no λ (may be empty).
using PairFailureSink = std::function<void(const std::string&)>;

// Pairs of images of different sizes, images that cannot be read, pairs without a model and
// pairs whose model does not determine λ (LambdaCertainty) give no λ (reported to
// `on_failure`): they abstain from the folder's consensus.
PairLambdaEstimator shared_lambda_estimator(PairOptions options, PairFailureSink on_failure = {});

}  // namespace radmatch
