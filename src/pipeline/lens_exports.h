// The distortion of an undistort/distort run written for other programs (imaging/lens_export.h):
// an OpenCV camera (YAML) and a COLMAP cameras.txt line, for the size the user gives, else the
// report's image, else the first input's.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "imaging/lens_export.h"
#include "io/paths.h"
#include "pipeline/undistort_run.h"

namespace radmatch {

struct LensExportRequest {
  std::string opencv_path, colmap_path;  // empty: not written
  std::string opencv_model = "rational";     // or "polynomial" (k1 k2 k3)
  std::string colmap_model = "FULL_OPENCV";  // (rational) or "RADIAL", "OPENCV" (k1 k2)
  std::optional<double> focal_px;            // default: nominal, the scale s
  std::optional<std::array<int, 2>> size;    // default: the report's image, else the first input
  bool any() const { return !opencv_path.empty() || !colmap_path.empty(); }
};

struct LensExportWritten {
  std::string format;  // "OpenCV rational", "OpenCV polynomial", "COLMAP FULL_OPENCV", "COLMAP RADIAL", "COLMAP OPENCV"
  std::string path;
  DivisionCamera camera;
  double focal_px = 0.0;
  bool focal_nominal = true;
  imaging::BrownConradyFit fit;
};

// Throws InputError when an export would replace an input (an image of the plan or the
// report), OptionError("size") when no size is known; writes atomically.
std::vector<LensExportWritten> write_lens_exports(const LensExportRequest& request, const DistortionSource& distortion,
                                                  const imaging::BatchPlan& plan);

// The same for a camera already known (calibrate's): `focal_px` is the estimated focal length,
// used unless the request gives one (then neither is nominal). request.size is ignored: the
// camera's own size is exported. Throws InputError when an export is one of `inputs`.
std::vector<LensExportWritten> write_camera_exports(const LensExportRequest& request, const DivisionCamera& camera,
                                                    std::optional<double> focal_px, const InputFiles& inputs);

}  // namespace radmatch
