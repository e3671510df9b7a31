// The JSON report of `radmatch calibrate` (README, "calibrate's report"), made from its typed
// result (pipeline/calibrate.h).
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/calibrate.h"

namespace radmatch {

nlohmann::json calibrate_report_json(const CalibrateResult& result);

}  // namespace radmatch
