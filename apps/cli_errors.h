// Library errors worded in the command line's terms: the library names no options (its
// errors say "full fit", "the output folder"), the front end adds the flags.
#pragma once

#include <string>

#include "imaging/batch.h"
#include "imaging/warp_geometry.h"
#include "io/errors.h"

namespace radmatch::cli {

// "--fit full: ..." for a FitError, else what().
std::string cli_message(const InputError& error);

// plan_batch's refusal with the way out ("choose another --out folder").
InputError with_out_hint(const imaging::PlanError& error);

}  // namespace radmatch::cli
