// What `radmatch undistort` and `radmatch distort` do once their flags are read
// (apps/cmd_undistort.cpp): the distortion from the flags, λ estimated from the inputs, the
// exports, the warp run (src/pipeline/undistort_run.h), the sidecar, the summary, the exit code.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "imaging/batch.h"
#include "imaging/warp_geometry.h"
#include "lens_export_flags.h"

namespace radmatch::cli {

struct WarpOptions {
  std::vector<std::string> inputs;
  std::string out;
  bool recursive = false;
  std::optional<double> lambda, lambda_px;
  std::string center, from, fit = "same", interp = "linear", size;
  int image = 1;
  bool inverse = false;
  imaging::BatchOptions batch;  // jobs, encoding, overwrite, sync: set by the flags directly
  LensExportFlags exports;
  std::optional<double> focal;
  bool estimate = false;  // λ from the inputs themselves (calibrate over them, else pairs of neighbouring images)
  std::string board;      // with estimate: COLSxROWS, the inner corners of a chessboard in the inputs
  // A video input (its only input): which frames, and the frames' image format.
  int every = 1;
  std::string frames, frame_format = "png";
  int estimate_pairs = 20;
};

int run_warp_command(const char* command, imaging::WarpDirection direction, WarpOptions options);

}  // namespace radmatch::cli
