#include "pipeline/folder_pair_lambda.h"

#include "io/errors.h"

namespace radmatch {

PairLambdaEstimator shared_lambda_estimator(PairOptions options, PairFailureSink on_failure) {
  options.estimate.distortion = DistortionMode::Shared;
  return [options, on_failure](const std::string& a, const std::string& b) -> std::optional<PairLambda> {
    auto fail = [&](const std::string& why) -> std::optional<PairLambda> {
      if (on_failure) on_failure(a + " " + b + ": " + why);
      return std::nullopt;
    };
    try {
      PairOutcome out = match_pair_files(a, b, options);
      const TwoViewEstimate& est = out.estimate();
      if (est.images.size() == 2 && !est.images[0].same_size(est.images[1])) return fail("the images differ in size");
      const ModelEstimate* m = est.reported_model();
      if (!m) return fail(est.failure.empty() ? "no model" : est.failure);
      // A pair that cannot fix λ abstains: its pinhole model's λ = 0 is no vote for zero. The
      // second motion (a planar object moving in front of a static background) can fix it.
      if (const auto l = est.lens_lambda()) return PairLambda{l->lambda.x(), l->sigma.x()};
      if (!m->lambda_certainty.determined) {
        std::string why = "abstains, lambda not determined: " + m->lambda_certainty.reason;
        if (const auto& sm = est.second_motion)
          why += sm->model ? "; second motion's H: " + sm->model->lambda_certainty.reason
                           : "; no second motion: " + sm->failure;
        return fail(why);
      }
      return fail("abstains, lambda has no standard deviation (no refinement)");
    } catch (const InputError& e) {
      return fail(e.what());
    } catch (const IoError& e) {
      return fail(e.what());
    }
  };
}

}  // namespace radmatch
