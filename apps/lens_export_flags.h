// The lens export flags that `undistort`/`distort` and `calibrate` share (--export-opencv,
// --opencv-model, --export-colmap, --colmap-model), and the line each written export prints.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "pipeline/lens_exports.h"

namespace radmatch::cli {

struct LensExportFlags {
  std::string opencv, colmap, opencv_model = "rational", colmap_model = "FULL_OPENCV";
};

void add_lens_export_flags(CLI::App* cmd, LensExportFlags* flags);

// "OpenCV rational camera (WxH, f F, k1 … , fit RMS … px, max … px) -> PATH", one per export.
void print_lens_exports(const std::vector<LensExportWritten>& written);

}  // namespace radmatch::cli
