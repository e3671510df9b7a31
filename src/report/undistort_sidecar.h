// The record of an `undistort` / `distort` run, radmatch-COMMAND.json in the output folder
// (README: undistort): the distortion and its source, per image size the camera and output
// geometry, the counts, failures and stage times.
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/undistort_run.h"

namespace radmatch {

nlohmann::json warp_sidecar_json(const WarpRunOptions& options, const DistortionSource& distortion,
                                 const imaging::BatchPlan& plan, const WarpRun& run);
// Writes it atomically to sidecar_path(options); throws IoError.
void write_warp_sidecar(const WarpRunOptions& options, const DistortionSource& distortion,
                        const imaging::BatchPlan& plan, const WarpRun& run);

}  // namespace radmatch
