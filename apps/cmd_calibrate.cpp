// `radmatch calibrate INPUT`: the lens of one camera (λ with its σ, the focal length, optionally
// the distortion centre) from a video or a folder of its images (src/pipeline/calibrate.h).

#include <cstdio>
#include <iostream>

#include "cli_common.h"
#include "io/errors.h"
#include "features/board_corners.h"
#include "io/paths.h"
#include "lens_export_flags.h"
#include "pipeline/calibrate.h"
#include "progress.h"
#include "report/calibrate_report.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

void print_calibration(std::ostream& out, const CalibrateResult& r) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: %d views (%s, every %d), %d frames failed to decode; %d of %d neighbour pairs verified\n",
                r.input.c_str(), r.frames_read, r.video ? "video" : "folder", r.every, r.frames_failed,
                r.pairs_verified, r.pairs_verified + r.pairs_failed);
  out << line;
  if (r.method == "board") {
    int boards = 0;
    for (const auto& v : r.views) boards += v.board_corners > 0 ? 1 : 0;
    std::snprintf(line, sizeof line, "board found in %d of %d views; %d views pooled (each its own H from the board), %d corners\n",
                  boards, r.frames_read, r.pooled ? r.pooled->pairs_used : 0, r.observations);
  } else if (r.method == "pooled_pairs") {
    std::snprintf(line, sizeof line, "tracks did not determine lambda; %d verified neighbour pairs pooled, %d inliers\n",
                  r.pooled ? r.pooled->pairs_used : 0, r.observations);
  } else {
    std::snprintf(line, sizeof line, "tracks over 3 or more views: %d; %d observations adjusted; median track motion %.1f px\n",
                  r.tracks, r.observations, r.median_motion_px);
  }
  out << line;
  if (!r.found) {
    out << "no calibration: " << r.failure << "\n";
    return;
  }
  char sigma[32] = "?";
  if (r.lambda_sigma) std::snprintf(sigma, sizeof sigma, "%.2g", *r.lambda_sigma);
  char focal[96];
  std::snprintf(focal, sizeof focal, "%.1f px (%s)", r.focal_px, r.focal_source.c_str());
  if (r.method == "pooled_pairs" || (r.method == "board" && r.focal_source == "none"))
    std::snprintf(focal, sizeof focal, "not estimated (pairs' models)");
  else if (!r.focal_determined && r.focal_sigma_px)
    std::snprintf(focal, sizeof focal, "%.1f px (%s, not determined: sigma %.0f %%)", r.focal_px,
                  r.focal_source.c_str(), 100.0 * *r.focal_sigma_px / r.focal_px);
  else if (!r.focal_determined)
    std::snprintf(focal, sizeof focal, "%.1f px (%s, not determined)", r.focal_px, r.focal_source.c_str());
  std::snprintf(line, sizeof line, "lambda %.5f +- %s (lambda_px %.4g), focal %s, centre (%.1f, %.1f)%s, rms %.3f px\n",
                r.lambda, sigma, r.lambda_px(),
                focal, r.centre_px.x(), r.centre_px.y(), r.centre_fitted ? " fitted" : "",
                r.rms_px);
  out << line;
  if (r.halves_lambda) {
    std::snprintf(line, sizeof line, "halves: %.4f +- %.4f and %.4f +- %.4f\n", (*r.halves_lambda)[0],
                  (*r.halves_sigma)[0], (*r.halves_lambda)[1], (*r.halves_sigma)[1]);
    out << line;
  }
  out << (r.lambda_determined ? "lambda determined" : "lambda not determined: " + r.reason) << "\n";
  std::snprintf(line, sizeof line, "time %.0f ms\n", total_ms(r.timing_ms));
  out << line;
}

}  // namespace

void add_calibrate_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand(
      "calibrate", "The lens of one camera from a video or a folder of its images: one lambda over many views");
  struct Options {
    std::string input, frames, center, matcher = "auto", json, board;
    CalibrateOptions cal;
    LensExportFlags exports;
    std::optional<double> focal;
    uint64_t seed = 0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("INPUT", o->input, "A video file (any OpenCV/FFmpeg reads) or a folder of one camera's images")
      ->required();
  cmd->add_option("--every", o->cal.frames.every,
                  "Use every Nth frame (default 0, automatic: every image of a folder, about 6 frames a second of a video)")
      ->check(integer_range(0, 1000000));
  cmd->add_option("--frames", o->frames, "FROM:TO, the frames to use (0-based, TO included; FROM: or :TO)");
  cmd->add_option("--focal", o->focal, "The focal length in pixels, when known (default: EXIF, else estimated)")
      ->check(finite_range(1e-9, 1e9));
  cmd->add_option("--center", o->center,
                  "The distortion centre: X,Y in pixels, or a calibration file whose principal point it is (OpenCV "
                  "camera_matrix, Kalibr/EuRoC intrinsics, COLMAP cameras.txt; default: the image centre)")
      ->check(center_validator());
  cmd->add_flag("--fit-center,--fit-centre", o->cal.fit_centre, "Estimate the distortion centre too");
  cmd->add_option("--board", o->board,
                  "COLSxROWS: the views show a chessboard of this many inner corners (e.g. 9x6); lambda from its corners, "
                  "each view's board a homography of the board's grid, all pooled with one lambda");
  cmd->add_option("--matcher", o->matcher, "Neighbouring views' matcher: auto (correlation, else SIFT), ncc, sift")
      ->check(CLI::IsMember({"auto", "ncc", "sift"}));
  cmd->add_option("--window", o->cal.window_views, "Views per bundle adjustment (longer inputs: several, pooled)")
      ->check(integer_range(3, 100000));
  cmd->add_option("--threshold", o->cal.outlier_px, "Observations farther than this (px) leave the adjustment")
      ->check(finite_range(1e-6, 1e6));
  cmd->add_option("--max-lambda-sigma", o->cal.max_lambda_sigma, "lambda is determined when its sigma is at most this")
      ->check(finite_range(1e-9, 10));
  cmd->add_option("--seed", o->seed, "RANSAC's random seed (same seed, same result)")->check(unsigned_64());
  cmd->add_option("--json", o->json, "Write the report (README: calibrate's report) to FILE, or - for stdout");
  add_lens_export_flags(cmd, &o->exports);

  run = [o]() {
    CalibrateOptions cal = o->cal;
    if (!o->frames.empty() && !parse_frames(o->frames, &cal.frames))
      throw OptionError("frames", "'" + o->frames + "' is not FROM:TO");
    if (!o->center.empty()) {
      const GivenCenter g = parse_given_center(o->center);  // checked at parsing (center_validator)
      cal.centre_px = g.center;
      cal.centre_size = g.size;
    }
    cal.focal_px = o->focal;
    if (!o->board.empty()) {
      cal.board = parse_board_size(o->board);
      if (!cal.board) throw OptionError("board", "'" + o->board + "' is not COLSxROWS (inner corners, each at least 2)");
    }
    cal.pair.matcher = o->matcher == "ncc" ? MatcherKind::Ncc : o->matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;
    cal.pair.estimate.ransac.seed = o->seed;
    if (!o->json.empty() && o->json != "-") refuse_overwriting_input(o->json, {o->input}, "--json " + o->json);
    for (const auto& [flag, path] : {std::pair{"--export-opencv ", o->exports.opencv}, {"--export-colmap ", o->exports.colmap}})
      if (!path.empty()) refuse_overwriting_input(path, {o->input, o->json}, flag + path);
    ProgressBar progress("calibrate");
    cal.progress = [&progress](const std::string&, int done, int total) { progress.update(done, total); };
    const CalibrateResult r = calibrate(o->input, cal);
    progress.finish();
    print_calibration(o->json == "-" ? std::cerr : std::cout, r);
    write_report(o->json, calibrate_report_json(r));
    if (!r.found) return kNoModel;
    const LensExportRequest request{o->exports.opencv, o->exports.colmap, o->exports.opencv_model,
                                    o->exports.colmap_model, std::nullopt, std::nullopt};
    if (!request.any()) return kOk;
    // A lens file is acted on without its σ: written only for a determined λ.
    if (!r.lambda_determined) {
      std::cerr << "exports not written: lambda not determined (" << r.reason << ")\n";
      return kNoModel;
    }
    const DivisionCamera camera = DivisionCamera::for_image(r.frame.width, r.frame.height, r.lambda, r.centre_px);
    // An undetermined focal length is not exported as if it were known: the files carry the
    // nominal one and say so.
    print_lens_exports(write_camera_exports(request, camera, r.focal_determined ? std::optional<double>(r.focal_px) : std::nullopt,
                                            InputFiles({o->input})));
    return kOk;
  };
}

}  // namespace radmatch::cli
