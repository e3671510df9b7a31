// The distortion of one image of a `pair`/`estimate` JSON report (README: "The JSON report"):
// λ of the report's selected model if present, else of F, else of H; the image's centre.
#pragma once

#include <Eigen/Core>
#include <string>

namespace radmatch {

struct ReportDistortion {
  std::string model;  // "F" or "H"
  double lambda = 0.0;
  int width = 0, height = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double scale = 1.0;
};

// image: 1 or 2. Throws InputError naming the file for unreadable or incomplete reports.
ReportDistortion read_report_distortion(const std::string& path, int image);

}  // namespace radmatch
