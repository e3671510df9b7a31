#include "pipeline/folder_pair_lambda.h"

#include "io/errors.h"

namespace radmatch {

PairLambdaEstimator shared_lambda_estimator(PairOptions options, PairFailureSink on_failure) {
  options.estimate.distortion = DistortionMode::Shared;
  return [options, on_failure](const std::string& a, const std::string& b) -> std::optional<double> {
    auto fail = [&](const std::string& why) -> std::optional<double> {
      if (on_failure) on_failure(a + " " + b + ": " + why);
      return std::nullopt;
    };
    try {
      PairOutcome out = match_pair_files(a, b, options);
      const Report& rep = out.report();
      if (rep.images.size() == 2 &&
          (rep.images[0].width != rep.images[1].width || rep.images[0].height != rep.images[1].height))
        return fail("the images differ in size");
      const ModelReport* m = nullptr;
      if (rep.selected_model && rep.models.count(*rep.selected_model)) m = &rep.models.at(*rep.selected_model);
      else if (rep.models.count("F")) m = &rep.models.at("F");
      if (!m) return fail(out.result.estimate.failure.empty() ? "no model" : out.result.estimate.failure);
      return m->lambda1;
    } catch (const InputError& e) {
      return fail(e.what());
    } catch (const IoError& e) {
      return fail(e.what());
    }
  };
}

}  // namespace radmatch
