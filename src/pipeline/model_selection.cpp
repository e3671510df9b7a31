// Which model the estimate reports (--model auto), and the F family's λ checked against the H
// among its inliers (two_view_stages.h).
#include <cstdio>
#include <optional>

#include "pipeline/lambda_checks.h"
#include "pipeline/two_view_stages.h"

namespace radmatch {

void cross_check_with_h(TwoViewEstimate& rep, ModelEstimate& h, double seed_score, const EstimateOptions& o) {
  ModelEstimate& f = rep.models.at(ModelKind::F);
  check_lambda_agreement(f, h, seed_score, o.seed_score_cutoff, o.max_lambda_sigma);
  doubt_degenerate_f(f, seed_score, o.seed_score_cutoff, rep.kind_name(ModelKind::F));
}

// The seed score's cutoff (EstimateOptions::seed_score_cutoff) decides between a homography and
// 3D structure; without a seed score, the one family found.
void select_model(TwoViewEstimate& rep, bool f_found, bool h_found, const EstimateOptions& o) {
  char why[200];
  const char* fname = rep.kind_name(ModelKind::F);
  std::optional<ModelKind> selected;
  if (rep.seed_score && *rep.seed_score >= o.seed_score_cutoff) {
    selected = ModelKind::H;
    std::snprintf(why, sizeof why,
                  "seed score %.3f >= %.2f: the %s inliers are explained by a homography (a plane or a "
                  "pure rotation), so %s is not determined",
                  *rep.seed_score, o.seed_score_cutoff, fname, fname);
  } else if (rep.seed_score) {
    selected = ModelKind::F;
    std::snprintf(why, sizeof why, "seed score %.3f < %.2f: the scene has 3D structure", *rep.seed_score,
                  o.seed_score_cutoff);
  } else if (f_found) {
    selected = ModelKind::F;
    std::snprintf(why, sizeof why, "no homography among the %s inliers", fname);
  } else if (h_found) {
    selected = ModelKind::H;
    std::snprintf(why, sizeof why, "no %s found; H on all correspondences", fname);
  }
  if (selected) rep.selection = ModelSelection{*selected, why};
}

}  // namespace radmatch
