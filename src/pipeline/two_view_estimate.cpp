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

std::optional<LensLambda> TwoViewEstimate::lens_lambda() const {
  auto of = [](const ModelEstimate* m, std::string source) -> std::optional<LensLambda> {
    if (!m || !m->lambda_certainty.determined || !m->lambda_certainty.sigma) return std::nullopt;
    return LensLambda{Eigen::Vector2d(m->lambda1, m->lambda2), *m->lambda_certainty.sigma, std::move(source)};
  };
  if (const auto k = reported_kind())
    if (auto l = of(model(*k), kind_name(*k))) return l;
  if (second_motion && second_motion->model) return of(&*second_motion->model, "second_motion");
  return std::nullopt;
}

}  // namespace radmatch
