#include "cli_errors.h"

namespace radmatch::cli {

std::string cli_message(const InputError& error) {
  if (const auto* fit = dynamic_cast<const imaging::FitError*>(&error))
    return fit->message([](imaging::FitMode m) { return std::string("--fit ") + imaging::fit_mode_name(m); });
  return error.what();
}

InputError with_out_hint(const imaging::PlanError& error) {
  switch (error.kind) {
    case imaging::PlanError::Kind::SharedOutput:
      return InputError(std::string(error.what()) + "; give them separately with different --out folders");
    case imaging::PlanError::Kind::OutputIsInput:
      return InputError(std::string(error.what()) + "; choose another --out folder");
    case imaging::PlanError::Kind::LinkIntoInput:
      return InputError("--out " + std::string(error.what()) + "; choose another --out folder");
    case imaging::PlanError::Kind::LinkInOutput:
      return InputError(std::string(error.what()) + "; remove the link or choose another --out folder");
  }
  return error;
}

}  // namespace radmatch::cli
