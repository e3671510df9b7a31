// Shared pieces of the subcommands: option parsing helpers and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "features/frame_source.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/pair_pipeline.h"

namespace radmatch::cli {

enum ExitCode { kOk = 0, kNoModel = 1, kBadInput = 2, kIoFailure = 3 };

// Each subcommand registers itself and sets `run` to the action to take when it is chosen.
using Action = std::function<int()>;
void add_synth_command(CLI::App& app, Action& run);
void add_estimate_command(CLI::App& app, Action& run);
void add_undistort_command(CLI::App& app, Action& run);
void add_distort_command(CLI::App& app, Action& run);
void add_pair_command(CLI::App& app, Action& run);
void add_rank_command(CLI::App& app, Action& run);
void add_features_command(CLI::App& app, Action& run);
void add_calibrate_command(CLI::App& app, Action& run);

// The robust-estimation options that estimate, pair and rank share.
struct EstimateCliOptions {
  std::string model = "auto", distortion, solver, lambda_selection = "ransac", lambda_range = "-2,1", json;
  std::string pinhole_search = "auto";
  std::optional<double> threshold;
  std::optional<double> focal, focal1, focal2;  // pixels
  bool no_refine = false, no_second_motion = false, no_misfit_sigma = false, rig = false;
  EstimateOptions est;
};
void add_estimate_options(CLI::App* cmd, EstimateCliOptions* options);
// --max-points and --max-features, the caps on Harris corners and SIFT features per image
// (pair, rank, features).
void add_feature_caps(CLI::App* cmd, PairOptions* pair);
EstimateOptions to_estimate_options(const EstimateCliOptions& options);
void print_summary(std::ostream& out, const TwoViewEstimate& result, int n_matches, double total_ms);

// The largest image side the tool takes anywhere (a size option, a synthetic render).
inline constexpr int kMaxImageSide = 1000000;
// "WxH" → (W, H): positive decimal integers up to kMaxImageSide; false for anything else.
bool parse_size(const std::string& text, int& width, int& height);
// A validator for a floating-point option: finite and in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator finite_range(double lo, double hi);
inline constexpr double kMaxFiniteOption = 1e300;  // finite_range(-it, it): any finite number
// A validator for an integer option: decimal digits with an optional '-', no exponent, hex or
// leading 0 (CLI11 would read 010 as octal), and in [lo, hi]: CLI11 itself saturates values past
// a 64-bit type's range (99999999999999999999 became a seed).
CLI::Validator integer_range(long long lo, long long hi);
// The same for a 64-bit unsigned option (a seed): [0, 2^64 - 1].
CLI::Validator unsigned_64();
// "FROM:TO", "FROM:" or ":TO" (frame numbers, 0-based, TO inclusive) into s->from and s->to;
// false for anything else.
bool parse_frames(const std::string& text, FrameSelection* s);
// --center1/--center2 (`pair`, `estimate`): each image's distortion centre, taken as exact in
// λ's σ when given (EstimateOptions::centers).
// A distortion centre as the user gives it: "X,Y" in pixels, or a calibration file whose
// principal point it is (imaging/camera_calibration.h: OpenCV, Kalibr/EuRoC or COLMAP), with the
// image size the file names.
struct GivenCenter {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  std::optional<std::array<int, 2>> size;
};
// Throws InputError naming the file when `text` is neither X,Y nor a calibration it can read.
GivenCenter parse_given_center(const std::string& text);
// A validator for such an option: a malformed point or an unreadable calibration is refused at
// parsing, the message naming the option.
CLI::Validator center_validator();

struct CenterFlags {
  std::string center1, center2;
  void add_to(CLI::App* cmd);
  // The given centres into options->centers (and a calibration's image size into
  // options->center_sizes).
  void apply(EstimateOptions* options) const;
};
// "X,Y" → a finite point; false for anything else.
bool parse_point(const std::string& text, Eigen::Vector2d* point);
// A validator for an X,Y option (a distortion centre): refused at parsing, so the message names
// the option that was given.
CLI::Validator point_validator();
CLI::Validator size_validator();

}  // namespace radmatch::cli
