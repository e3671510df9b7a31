#include "warp_command.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <thread>

#include "cli_common.h"
#include "cli_errors.h"
#include "interrupt.h"
#include "io/errors.h"
#include "pipeline/lens_exports.h"
#include "pipeline/undistort_run.h"
#include "progress.h"
#include "report/report_distortion.h"
#include "report/undistort_sidecar.h"

namespace radmatch::cli {

using namespace radmatch::imaging;

namespace {

constexpr double kMaxLambda = 10.0, kMaxLambdaPx = 1.0;

DistortionSource resolve_distortion(const WarpOptions& o) {
  const int given = (o.lambda ? 1 : 0) + (o.lambda_px ? 1 : 0) + (o.from.empty() ? 0 : 1) + (o.estimate ? 1 : 0);
  if (given != 1)
    throw InputError("give the distortion with exactly one of --lambda, --lambda-px, --from or --estimate");
  // λ beyond these bends no lens (normalised units: the image's half-size is 1); refused naming
  // the images it was given for.
  auto in_range = [&](const std::optional<double>& v, const char* flag, double limit) {
    if (!v || std::abs(*v) <= limit) return;
    char why[160];
    std::snprintf(why, sizeof why, "%s %g is outside [%g, %g]", flag, *v, -limit, limit);
    throw InputError(o.inputs.empty() ? std::string(why) : o.inputs.front() + ": " + why);
  };
  in_range(o.lambda, "--lambda", kMaxLambda);
  in_range(o.lambda_px, "--lambda-px", kMaxLambdaPx);
  DistortionSource d;
  d.lambda = o.lambda;
  d.lambda_px = o.lambda_px;
  if (!o.center.empty()) {
    const GivenCenter g = parse_given_center(o.center);  // checked at parsing (center_validator)
    d.center = g.center;
    d.center_size = g.size;
  }
  if (!o.from.empty()) {
    d.report = read_report_distortion(o.from, o.image);
    d.report_path = o.from;
    d.report_image = o.image;
  }
  return d;
}

// Writes the exports and prints what was written, with the fit of the exported model.
// Without --size, `size` (a video's), else the report's or the first input's.
void write_exports(const WarpOptions& o, const DistortionSource& d, const BatchPlan& plan,
                   std::optional<std::array<int, 2>> size = std::nullopt) {
  LensExportRequest r{o.exports.opencv, o.exports.colmap, o.exports.opencv_model, o.exports.colmap_model, o.focal, size};
  int w = 0, h = 0;
  if (parse_size(o.size, w, h)) r.size = std::array<int, 2>{w, h};
  print_lens_exports(write_lens_exports(r, d, plan));
}

void print_summary(const char* command, const BatchPlan& plan, const BatchResult& r, const std::string& out) {
  const int skipped = static_cast<int>(plan.existing.size()) + r.skipped;
  const int failed = static_cast<int>(plan.failed.size() + r.failures.size());
  std::printf("%s: %d done, %d skipped, %d failed in %.1f s (%.2f images/s) -> %s\n", command, r.done, skipped, failed,
              r.wall_seconds, r.wall_seconds > 0 ? r.done / r.wall_seconds : 0.0, out.c_str());
  if (skipped > 0) std::printf("skipped: %d outputs already existed and were kept (--overwrite replaces them)\n", skipped);
  if (plan.ignored > 0) std::printf("ignored: %d files in the folders are not images by their names\n", plan.ignored);
  const double t = r.seconds.total();
  if (t > 0)
    std::printf("time per stage: read %.0f%%, decode %.0f%%, remap table %.0f%%, remap %.0f%%, encode %.0f%%, write %.0f%%\n",
                100 * r.seconds.read / t, 100 * r.seconds.decode / t, 100 * r.seconds.table / t,
                100 * r.seconds.remap / t, 100 * r.seconds.encode / t, 100 * r.seconds.write / t);
  if (!r.unavailable.empty())
    std::printf("stopped: outputs cannot be written any more, %d images not processed (%s)\n", r.not_started,
                r.unavailable.c_str());
  if (r.interrupted)
    std::printf("interrupted: %d images not processed; no partial files were left\n", r.not_started);
}

// --estimate: the consensus λ of neighbouring pairs of the inputs (in the order of their
// paths), in the normalised units of each image.
std::optional<FolderLambda> estimate_lambda(const WarpOptions& o, const BatchPlan& plan,
                                            std::vector<std::string>& images) {
  images = images_by_path(plan);
  if (images.size() < 2) throw InputError("--estimate: needs at least two input images");
  ProgressBar progress("estimate");
  InputsLambdaOptions lo;
  lo.max_pairs = o.estimate_pairs;
  lo.on_pair_failure = [&](const std::string& line) { progress.print_line("radmatch: --estimate: " + line); };
  lo.on_progress = [&](int finished, int total) { progress.update(finished, total); };
  const auto folder = estimate_inputs_lambda(images, lo);
  progress.finish();
  if (!folder) {
    std::cerr << "radmatch: --estimate: cannot tell: none of the "
              << folder_pair_budget(static_cast<int>(images.size()), o.estimate_pairs)
              << " pairs tried determined λ (too little motion between the images, no overlap, or a scene the model "
                 "does not fit): give it with --lambda, or use views taken from different positions\n";
    return std::nullopt;
  }
  if (!folder->agreed && folder->pairs_estimated < 2) {
    std::cerr << "radmatch: --estimate: cannot tell: only one pair determined λ (" << folder->lambda << "; "
              << folder->pairs_tried - 1 << " abstained), and one pair is no consensus: give it with --lambda, or use "
              << "more views taken from different positions\n";
    return std::nullopt;
  }
  if (!folder->agreed) {
    std::cerr << "radmatch: --estimate: cannot tell: the " << folder->pairs_estimated
              << " pairs that determined λ disagree (at most " << folder->pairs_agreeing
              << " agree, on " << folder->lambda << "; " << folder->pairs_tried - folder->pairs_estimated
              << " abstained): give it with --lambda, or use more views taken from different positions\n";
    return std::nullopt;
  }
  std::printf("estimated lambda %.6g (sigma %.2g, spread %.3g; %d of %d pairs agree, %d gave a lambda, %d abstained)\n",
              folder->lambda, folder->sigma, folder->spread, folder->pairs_agreeing, folder->pairs_tried,
              folder->pairs_estimated, folder->pairs_tried - folder->pairs_estimated);
  return folder;
}

// The warp run (`run`, under Ctrl-C handling, with a progress bar), then the sidecar, the
// summary and the exit code.
int run_and_report(const char* command, WarpRunOptions wo, const DistortionSource& distortion, const BatchPlan& plan,
                   const std::string& out, const std::function<WarpRun(const WarpRunOptions&)>& run_fn) {
  ProgressBar progress(command);
  wo.batch.on_error = [&](const std::string& line) { progress.print_line("radmatch: " + line); };
  wo.batch.on_progress = [&](int finished, int total) { progress.update(finished, total); };
  wo.batch.describe_error = cli_message;
  TempFileRegistry temps;
  WarpRun run;
  {
    InterruptGuard guard(&temps);
    wo.batch.stop = &InterruptGuard::stop_flag();
    wo.batch.temps = &temps;
    run = run_fn(wo);
    progress.finish();
  }
  bool sidecar_failed = false;
  try {
    write_warp_sidecar(wo, distortion, plan, run);
  } catch (const IoError& e) {
    std::cerr << "radmatch: " << e.what() << "\n";
    sidecar_failed = true;
  }
  print_summary(command, plan, run.batch, out);
  if (run.video && run.video->frames_failed > 0)
    std::printf("%s: %d frames failed to decode and were skipped\n", run.video->path.c_str(), run.video->frames_failed);
  if (run.batch.interrupted) return kInterruptedExit;
  if (sidecar_failed || run.output_failed()) return kIoFailure;
  if (run.input_failed(plan)) return kBadInput;
  return kOk;
}

// calibrate's result when it determined λ (printed), else none and why on stderr; `what` names
// the views ("the 63 images", "the video's frames"), `then` what is tried next.
std::optional<CalibrateResult> determined_calibration(std::optional<CalibrateResult> r, const std::string& what,
                                                      const std::string& then) {
  if (!r) return std::nullopt;
  if (!r->found || !r->lambda_determined) {
    std::cerr << "radmatch: --estimate: calibrate over " << what << ": cannot tell ("
              << (r->found ? r->reason : r->failure) << ")" << then << "\n";
    return std::nullopt;
  }
  if (r->method == "tracks")
    std::printf("estimated lambda %.6g (sigma %.2g; calibrate: %d views, %d tracks, focal %.1f px)\n", r->lambda,
                r->lambda_sigma.value_or(0.0), r->frames_read, r->tracks, r->focal_px);
  else
    std::printf("estimated lambda %.6g (sigma %.2g; calibrate, %s: %d of %d views pooled)\n", r->lambda,
                r->lambda_sigma.value_or(0.0), r->method.c_str(), r->pooled ? r->pooled->pairs_used : 0, r->frames_read);
  return r;
}

// --estimate on three or more images of one size: calibrate over them in the order of their paths
// (one λ of all views, pipeline/calibrate.h); none when it does not determine λ (it says why on
// stderr, and the pairs' consensus is tried).
// With a chessboard (--board), the board's corners alone (calibrate_pooled.h), and no pairs after.
std::optional<CalibrateResult> calibrate_estimate(const BatchPlan& plan, std::optional<BoardSize> board) {
  const std::vector<std::string> images = images_by_path(plan);
  if (images.size() < (board ? 2u : 3u)) return std::nullopt;
  ProgressBar progress("calibrate");
  auto r = calibrate_inputs(images, board, [&](int done, int total) { progress.update(done, total); });
  progress.finish();
  return determined_calibration(std::move(r), "the " + std::to_string(images.size()) + " images",
                                board ? ": give it with --lambda" : "; trying pairs of them");
}

// --board's size, or none without it; throws OptionError when it does not parse.
std::optional<BoardSize> board_option(const WarpOptions& o) {
  if (o.board.empty()) return std::nullopt;
  const auto b = parse_board_size(o.board);
  if (!b) throw OptionError("board", "'" + o.board + "' is not COLSxROWS (inner corners, each at least 2)");
  return b;
}

// One video in: its frames out as images (pipeline/undistort_run.h), λ given or calibrated over
// the clip (calibrate's own choice of frames, about 6 a second).
int run_video_command(const char* command, const WarpOptions& o, DistortionSource distortion,
                      const WarpRunOptions& base) {
  const std::string& video = o.inputs.front();
  FrameSelection frames{.every = o.every, .from = 0, .to = std::nullopt};
  if (!o.frames.empty() && !parse_frames(o.frames, &frames))
    throw OptionError("frames", "'" + o.frames + "' is not FROM:TO");
  frames.check();
  if (o.estimate) {
    ProgressBar progress("calibrate");
    CalibrateOptions co;
    co.board = board_option(o);
    co.progress = [&](const std::string&, int done, int total) { progress.update(done, total); };
    auto r = calibrate(video, co);
    progress.finish();
    distortion.calibrated = determined_calibration(std::move(r), video, ": give it with --lambda");
    if (!distortion.calibrated) return kNoModel;
    distortion.lambda = distortion.calibrated->lambda;
  }
  if (!o.exports.opencv.empty() || !o.exports.colmap.empty()) {
    // The video's own size: calibrate's frames', else its first frame's.
    std::optional<std::array<int, 2>> size;
    if (distortion.calibrated)
      size = std::array<int, 2>{distortion.calibrated->frame.width, distortion.calibrated->frame.height};
    else if (const auto first = open_frames(video, frames)->next())
      size = std::array<int, 2>{first->colour.cols, first->colour.rows};
    write_exports(o, distortion, BatchPlan{}, size);
  }

  return run_and_report(command, base, distortion, BatchPlan{}, o.out, [&](const WarpRunOptions& wo) {
    return run_video_warp(video, frames, o.frame_format, distortion, wo);
  });
}

// The first input named as a video (by its extension), or null.
const std::string* video_input(const std::vector<std::string>& inputs) {
  const auto v = std::find_if(inputs.begin(), inputs.end(), [](const std::string& p) { return is_video_path(p); });
  return v == inputs.end() ? nullptr : &*v;
}

BatchPlan plan_inputs(const char* command, const WarpOptions& o) {
  if (o.inputs.empty()) return {};
  PlanOptions po;
  po.out_dir = o.out;
  po.recursive = o.recursive;
  po.overwrite = o.batch.overwrite;
  BatchPlan plan;
  try {
    plan = plan_batch(o.inputs, po);
  } catch (const PlanError& e) {
    throw with_out_hint(e);
  }
  if (plan.todo.empty() && plan.existing.empty() && plan.failed.empty())
    throw InputError(std::string(command) + ": no images found in the inputs" +
                     (o.recursive ? "" : " (--recursive descends into subfolders)"));
  return plan;
}

}  // namespace

int run_warp_command(const char* command, WarpDirection direction, WarpOptions o) {
  DistortionSource distortion = resolve_distortion(o);
  WarpRunOptions wo;
  wo.command = command;
  wo.out_dir = o.out;
  wo.direction = direction;
  wo.fit = *parse_fit_mode(o.fit);
  BatchOptions& bo = wo.batch = o.batch;
  bo.interp = *parse_interpolation(o.interp);
  if (bo.jobs <= 0) bo.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.inputs.empty() && o.exports.opencv.empty() && o.exports.colmap.empty())
    throw InputError(std::string(command) + ": no input images (and no export asked for)");
  if (!o.inputs.empty() && o.out.empty()) throw InputError(std::string(command) + ": give the output folder with --out DIR");

  if (const std::string* video = video_input(o.inputs)) {
    if (o.inputs.size() != 1)
      throw InputError(*video + ": a video is warped on its own: give one video and no other inputs");
    return run_video_command(command, o, std::move(distortion), wo);
  }
  if (o.every != 1 || !o.frames.empty() || o.frame_format != "png")
    throw OptionError(o.every != 1 ? "every" : !o.frames.empty() ? "frames" : "frame-format", "only for a video input");

  const BatchPlan plan = plan_inputs(command, o);
  if (o.estimate) {
    if (o.inputs.empty()) throw InputError("--estimate: give the images to estimate λ from");
    const auto board = board_option(o);
    distortion.calibrated = calibrate_estimate(plan, board);
    if (distortion.calibrated) {
      distortion.lambda = distortion.calibrated->lambda;
    } else if (board) {
      return kNoModel;
    } else {
      distortion.estimated = estimate_lambda(o, plan, distortion.estimate_images);
      if (!distortion.estimated) return kNoModel;
      distortion.lambda = distortion.estimated->lambda;
    }
  }
  write_exports(o, distortion, plan);
  if (o.inputs.empty()) return kOk;

  return run_and_report(command, wo, distortion, plan, o.out,
                        [&](const WarpRunOptions& w) { return run_warp(plan, distortion, w); });
}

}  // namespace radmatch::cli
