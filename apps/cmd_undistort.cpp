// `radmatch undistort` and `radmatch distort`: their flags; what they then do is
// run_warp_command (apps/warp_command.h), over the library's warp run (src/pipeline/undistort_run.h).
#include <memory>

#include "cli_common.h"
#include "warp_command.h"

namespace radmatch::cli {
namespace {

using namespace radmatch::imaging;

void add_warp_command(CLI::App& app, Action& run, const char* name, WarpDirection direction) {
  const bool undistort = direction == WarpDirection::Undistort;
  auto* cmd = app.add_subcommand(
      name, undistort ? "Remove division-model distortion from images and folders of images (straight lines back)"
                      : "Apply a division-model distortion to images (the exact inverse of undistort)");
  auto o = std::make_shared<WarpOptions>();
  o->batch.jobs = 0;  // the number of cores unless --jobs
  cmd->add_option("INPUT", o->inputs, "Images and/or folders of images (.jpg .jpeg .png .tif .tiff .bmp), or one video (frames out as images)");
  cmd->add_option("--out", o->out, "Output folder (created; mirrors the input tree, same names and formats)");
  cmd->add_flag("-r,--recursive", o->recursive, "Descend into subfolders");
  auto* l = cmd->add_option("--lambda", o->lambda, "Division-model λ in [-10, 10], normalised units (negative = barrel)")
                ->check(finite_range(-kMaxFiniteOption, kMaxFiniteOption));  // the range: run_warp_command, naming the input
  auto* lp = cmd->add_option("--lambda-px", o->lambda_px, "λ in pixels (λ/s²), in [-1, 1]")
                 ->check(finite_range(-kMaxFiniteOption, kMaxFiniteOption));
  auto* from = cmd->add_option("--from", o->from, "λ and centre from a pair/estimate JSON report");
  l->excludes(lp)->excludes(from);
  lp->excludes(from);
  cmd->add_option("--image", o->image, "With --from: whose distortion, image 1 or 2")->check(integer_range(1, 2))
      ->needs(from)->capture_default_str();
  auto* center = cmd->add_option("--center", o->center,
                                 "Distortion centre: X,Y in pixels, or a calibration file whose principal point it is "
                                 "(OpenCV camera_matrix, Kalibr/EuRoC intrinsics, COLMAP cameras.txt; default: the "
                                 "image centre)")
                     ->check(center_validator())
                     ->excludes(from);
  cmd->add_option("--fit", o->fit, "crop (largest rectangle without empty pixels) | full (every source pixel) | same (source size)")
      ->check(CLI::IsMember({"crop", "full", "same"}))
      ->capture_default_str();
  cmd->add_option("--interp", o->interp, "linear | cubic | lanczos")
      ->check(CLI::IsMember({"linear", "cubic", "lanczos"}))
      ->capture_default_str();
  cmd->add_option("--quality", o->batch.encode.jpeg_quality, "JPEG quality")->check(integer_range(1, 100))->capture_default_str();
  cmd->add_option("--png-compression", o->batch.encode.png_compression, "PNG zlib level (lossless at every level)")
      ->check(integer_range(0, 9))->capture_default_str();
  cmd->add_option("-j,--jobs", o->batch.jobs, "Images processed at once (default: the number of cores)")->check(integer_range(1, 1024));
  cmd->add_flag("--overwrite", o->batch.overwrite, "Replace existing outputs (default: keep them)");
  cmd->add_flag("--sync", o->batch.sync, "fsync every output before it is renamed into place (survives power loss)");
  if (undistort) {
    auto* est = cmd->add_flag("--estimate", o->estimate,
                              "Estimate λ from the inputs: radmatch calibrate over them (a video, or three or more images); "
                              "where that cannot tell, radmatch pair on neighbouring images, consensus by kernel voting");
    // The pair estimates assume the image centre as the distortion centre.
    est->excludes(l)->excludes(lp)->excludes(from)->excludes(center);
    cmd->add_option("--estimate-pairs", o->estimate_pairs, "With --estimate: pairs tried at most (neighbours first, then pairs further apart while there is no consensus)")
        ->check(integer_range(1, 100000))
        ->needs(est)
        ->capture_default_str();
    cmd->add_option("--board", o->board,
                    "With --estimate: COLSxROWS, the inputs show a chessboard of this many inner corners (e.g. 9x6): "
                    "lambda from its corners (as radmatch calibrate --board)")
        ->needs(est);
  }
  cmd->add_option("--every", o->every, "A video input: warp every Nth frame")->check(integer_range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "A video input: FROM:TO, the frames to warp (0-based, TO included; FROM: or :TO)");
  cmd->add_option("--frame-format", o->frame_format, "A video input: the frames' format, png (lossless) or jpg (--quality)")
      ->check(CLI::IsMember({"png", "jpg"}))
      ->capture_default_str();
  if (undistort) cmd->add_flag("--inverse", o->inverse, "Distort instead (the same as radmatch distort)");
  add_lens_export_flags(cmd, &o->exports);
  cmd->add_option("--focal", o->focal, "Focal length in pixels for the exports (default: nominal, the scale s)")
      ->check(finite_range(1e-3, 1e9));
  cmd->add_option("--size", o->size, "Image size WxH the exports describe (default: the report's or the first input's)")
      ->check(size_validator());
  run = [o, direction]() -> int {
    const WarpDirection d = o->inverse ? WarpDirection::Distort : direction;
    return run_warp_command(d == WarpDirection::Undistort ? "undistort" : "distort", d, *o);
  };
}

}  // namespace

void add_undistort_command(CLI::App& app, Action& run) {
  add_warp_command(app, run, "undistort", WarpDirection::Undistort);
}

void add_distort_command(CLI::App& app, Action& run) { add_warp_command(app, run, "distort", WarpDirection::Distort); }

}  // namespace radmatch::cli
