#include "pipeline/two_view_estimate.h"

namespace radmatch {

const char* lambda_selection_name(LambdaSelection s) { return s == LambdaSelection::Voting ? "voting" : "ransac"; }

const char* sampling_name(Sampling s) { return s == Sampling::Prosac ? "prosac" : "uniform"; }

std::optional<ModelKind> TwoViewEstimate::reported_kind() const {
  if (selection && models.count(selection->kind)) return selection->kind;
  if (models.count(ModelKind::F)) return ModelKind::F;
  if (models.count(ModelKind::H)) return ModelKind::H;
  return std::nullopt;
}

}  // namespace radmatch
