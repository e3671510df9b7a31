// The distortion of one image of a `pair`/`estimate` JSON report (README: "The JSON report"):
// λ of the report's selected model if present, else of F, else of H; the image's centre.
#pragma once

#include <string>

#include "pipeline/undistort_run.h"

namespace radmatch {

// image: 1 or 2. Throws InputError naming the file for unreadable or incomplete reports.
ReportDistortion read_report_distortion(const std::string& path, int image);

}  // namespace radmatch
