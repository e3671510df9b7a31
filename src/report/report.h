// The JSON report that `estimate`, `pair` and `rank --json` write (format in README.md).
// Fields are filled by the pipeline; to_json() is the one place that defines their names.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/image_frame.h"

namespace radmatch {

inline constexpr int kReportVersion = 1;

// An image as the report describes it: its path and its frame.
struct ImageInfo : ImageFrame {
  std::string path;
};

// Is the estimated distortion worth its parameters? MSAC costs (px², over all
// correspondences, at the model's threshold) of the refined pinhole and distortion models; the
// distortion is kept when the cost drops by more than the penalty (BIC: extra parameters ×
// σ̂² × ln(inliers), σ̂ the distortion model's RMS inlier error).
struct DistortionTest {
  double pinhole_cost = 0.0, distortion_cost = 0.0, penalty = 0.0;
  bool distortion_kept = true;
};

struct ModelReport {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  // docs/conventions.md, unit norm
  double lambda1 = 0.0, lambda2 = 0.0;               // normalised units
  double lambda_px1 = 0.0, lambda_px2 = 0.0;         // λ / s²
  std::string solver;
  int inliers = 0;
  double rms_px = 0.0;                    // RMS inlier error, distorted pixels
  std::optional<double> rms_px_initial;   // before refinement, when refinement ran
  std::optional<int> inliers_initial;
  double threshold_px = 0.0;
  int iterations = 0;
  std::vector<int> inlier_indices;        // into the report's matches
  std::optional<DistortionTest> distortion_test;
};

struct MatchRecord {
  Eigen::Vector2d x1, x2;  // pixels of the original images
};

struct Report {
  std::string command;
  std::vector<ImageInfo> images;
  std::map<std::string, ModelReport> models;  // "F", "H"
  std::optional<double> seed_score;
  std::optional<std::string> selected_model;  // --model auto: which one and why
  std::optional<std::string> selection_reason;
  std::vector<MatchRecord> matches;           // every correspondence the estimate saw
  std::vector<std::pair<std::string, double>> timing_ms;  // stage, ms; "total" last
  nlohmann::json extra = nlohmann::json::object();         // stage-specific extras

  nlohmann::json to_json() const;
};

nlohmann::json matrix_to_json(const Eigen::Matrix3d& M);

}  // namespace radmatch
