// The stages of estimate_two_view (estimate_pipeline.h) after each family's own estimate
// (family_stages.h), one file each (docs/architecture.md): the report's model of a family
// (estimate_pipeline.cpp), the choice of model and the cross-check of F's λ against the H among
// its inliers (model_selection.cpp), the second motion (second_motion.cpp). Internal to
// pipeline/.
#pragma once

#include <vector>

#include "pipeline/estimate_pipeline.h"

namespace radmatch {

// A family's result as the report's model.
ModelEstimate to_model_estimate(const FamilyResult& r, ModelKind kind, const EstimateOptions& o, const ImageInfo& a,
                                const ImageInfo& b);

// The F family's λ (F or E) against the H found among its inliers (lambda_checks.h): the two
// must agree, and at or above the seed-score cutoff F is degenerate.
void cross_check_with_h(TwoViewEstimate& rep, ModelEstimate& h, double seed_score, const EstimateOptions& o);

// --model auto: H when the seed score reaches the cutoff (no 3D structure), else F; F alone or H
// alone when only one was found (TwoViewEstimate::selection, with the reason).
void select_model(TwoViewEstimate& rep, bool f_found, bool h_found, const EstimateOptions& o);

// TwoViewEstimate::second_motion: when the reported model's λ is not determined, an H among
// the correspondences that it does not explain, with every check of its λ.
void search_second_motion(const TwoViewData& data, DistortionMode mode, const EstimateOptions& o,
                          const std::vector<int>& order, TwoViewEstimate& rep);

}  // namespace radmatch
