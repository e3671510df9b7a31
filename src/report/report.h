// The JSON report that `estimate`, `pair` and `rank --json` write (format in README.md, "The
// JSON report"): made here, and only here, from the library's typed results.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline/pair_pipeline.h"
#include "pipeline/rank_pipeline.h"
#include "pipeline/two_view_estimate.h"

namespace radmatch {

inline constexpr int kReportVersion = 1;

// What the command adds to a report beyond the library's results.
struct ReportContext {
  explicit ReportContext(std::string command_name) : command(std::move(command_name)) {}
  std::string command;                      // "estimate", "pair", "rank"
  std::optional<std::string> matches_file;  // estimate: the correspondence file
  std::vector<int> dropped_lines;           // estimate: its rows not estimated on (points outside the images)
  std::optional<std::array<std::string, 2>> undistorted_images;  // pair --undistort
};

nlohmann::json estimate_report_json(const TwoViewEstimate& estimate, const ReportContext& context);
// The estimate's report with the front end's facts and the whole pair's stage times.
nlohmann::json pair_report_json(const PairOutcome& pair, const ReportContext& context);

// A ranked pair's report: the pair's (command "rank"), or {command, images, error} for a pair
// that failed; with its "rank" block (score, inliers, λ's, tier, position in the pair list).
nlohmann::json rank_row_json(const RankRow& row);
// The row of a rank report (its "rank" block, images and error) back, for `rank --merge`;
// throws InputError naming `source` when the report has no rank block or a malformed one.
RankRow rank_row_from_json(const nlohmann::json& report, const std::string& source);

nlohmann::json matrix_to_json(const Eigen::Matrix3d& M);
// Stage → milliseconds, in the stages' order ("total" last).
nlohmann::json timing_json(const StageTimes& timing);

// Writes `report` (indented) to `path` atomically, or to stdout for "-"; nothing for "".
void write_report(const std::string& path, const nlohmann::json& report);

}  // namespace radmatch
