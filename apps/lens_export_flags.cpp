#include "lens_export_flags.h"

#include <cstdio>

namespace radmatch::cli {

void add_lens_export_flags(CLI::App* cmd, LensExportFlags* f) {
  cmd->add_option("--export-opencv", f->opencv,
                  "Write the distortion as an OpenCV camera (YAML: K, distortion coefficients, fit RMS and max)");
  cmd->add_option("--opencv-model", f->opencv_model,
                  "rational: k1 k2 p1 p2 k3 k4 k5 k6 (CALIB_RATIONAL_MODEL); polynomial: k1 k2 p1 p2 k3")
      ->check(CLI::IsMember({"rational", "polynomial"}))
      ->capture_default_str();
  cmd->add_option("--export-colmap", f->colmap, "Write the distortion as a COLMAP camera line (cameras.txt)");
  cmd->add_option("--colmap-model", f->colmap_model, "FULL_OPENCV (rational) | RADIAL | OPENCV")
      ->check(CLI::IsMember({"FULL_OPENCV", "RADIAL", "OPENCV"}))
      ->capture_default_str();
}

void print_lens_exports(const std::vector<LensExportWritten>& written) {
  for (const LensExportWritten& e : written) {
    std::printf("%s camera (%dx%d, f %.1f%s, k1 %.6g k2 %.6g", e.format.c_str(), e.camera.width, e.camera.height,
                e.focal_px, e.focal_nominal ? " nominal" : "", e.fit.k1, e.fit.k2);
    if (e.fit.coefficients >= 3) std::printf(" k3 %.6g", e.fit.k3);
    if (e.fit.rational()) std::printf(" k4 %.6g k5 %.6g k6 %.6g", e.fit.k4, e.fit.k5, e.fit.k6);
    std::printf(", fit RMS %.4f px, max %.4f px) -> %s\n", e.fit.rms_px, e.fit.max_px, e.path.c_str());
  }
}

}  // namespace radmatch::cli
