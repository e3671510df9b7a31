// `radmatch undistort` and `radmatch distort`: flags → the warp run over images and folders
// (src/pipeline/undistort_run.h), the exports for OpenCV and COLMAP, the summary, exit codes.
#include <cstdio>
#include <iostream>
#include <thread>

#include "cli_common.h"
#include "cli_errors.h"
#include "imaging/lens_export.h"
#include "interrupt.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/undistort_run.h"
#include "progress.h"
#include "report/report_distortion.h"
#include "report/undistort_sidecar.h"

namespace radmatch::cli {
namespace {

using namespace radmatch::imaging;

struct WarpOptions {
  std::vector<std::string> inputs;
  std::string out;
  bool recursive = false;
  std::optional<double> lambda, lambda_px;
  std::string center, from, fit = "same", interp = "linear", size;
  int image = 1;
  int quality = 95, png_compression = 1;
  int jobs = 0;
  bool overwrite = false, sync = false, inverse = false;
  std::string export_opencv, export_colmap, colmap_model = "RADIAL";
  std::optional<double> focal;
  bool estimate = false;  // λ from the folder itself (pairs of neighbouring images)
  int estimate_pairs = 20;
};

DistortionSource resolve_distortion(const WarpOptions& o) {
  const int given = (o.lambda ? 1 : 0) + (o.lambda_px ? 1 : 0) + (o.from.empty() ? 0 : 1) + (o.estimate ? 1 : 0);
  if (given != 1)
    throw InputError("give the distortion with exactly one of --lambda, --lambda-px, --from or --estimate");
  DistortionSource d;
  d.lambda = o.lambda;
  d.lambda_px = o.lambda_px;
  if (!o.center.empty()) {
    double cx = 0, cy = 0;
    char rest = 0;
    if (std::sscanf(o.center.c_str(), "%lf,%lf%c", &cx, &cy, &rest) != 2)
      throw InputError("--center: expected X,Y in pixels, got '" + o.center + "'");
    d.center = Eigen::Vector2d(cx, cy);
  }
  if (!o.from.empty()) {
    d.report = read_report_distortion(o.from, o.image);
    d.report_path = o.from;
    d.report_image = o.image;
  }
  return d;
}

// The image size the exports describe: --size, else the report's image, else the first input.
DivisionCamera export_camera(const WarpOptions& o, const DistortionSource& d, const BatchPlan& plan) {
  int w = 0, h = 0;
  if (!o.size.empty()) {
    parse_size(o.size, w, h);
  } else if (d.report) {
    w = d.report->width;
    h = d.report->height;
  } else {
    std::string first;
    if (!plan.todo.empty()) first = plan.todo.front().input;
    else if (!plan.existing.empty()) first = plan.existing.front().input;
    if (first.empty()) throw InputError("--export-opencv/--export-colmap: give --size WxH (no input image to take it from)");
    const cv::Mat im = decode_image(read_file_bytes(first), first);
    w = im.cols;
    h = im.rows;
  }
  return d.camera_for(w, h);
}

void write_exports(const WarpOptions& o, const DistortionSource& d, const BatchPlan& plan) {
  if (o.export_opencv.empty() && o.export_colmap.empty()) return;
  const DivisionCamera cam = export_camera(o, d, plan);
  const bool nominal = !o.focal;
  const double f = o.focal.value_or(cam.scale);
  if (!o.export_opencv.empty()) {
    const BrownConradyFit fit = fit_brown_conrady(cam, f, 3);
    write_file_atomically(o.export_opencv, opencv_yaml(cam, fit, nominal));
    std::printf("OpenCV camera (%dx%d, f %.1f%s, k1 %.6g k2 %.6g k3 %.6g, fit RMS %.3f px) -> %s\n", cam.width,
                cam.height, f, nominal ? " nominal" : "", fit.k1, fit.k2, fit.k3, fit.rms_px, o.export_opencv.c_str());
  }
  if (!o.export_colmap.empty()) {
    const BrownConradyFit fit = fit_brown_conrady(cam, f, 2);
    write_file_atomically(o.export_colmap, colmap_cameras_txt(cam, fit, nominal, o.colmap_model));
    std::printf("COLMAP %s camera (%dx%d, f %.1f%s, k1 %.6g k2 %.6g, fit RMS %.3f px) -> %s\n", o.colmap_model.c_str(),
                cam.width, cam.height, f, nominal ? " nominal" : "", fit.k1, fit.k2, fit.rms_px, o.export_colmap.c_str());
  }
}

// Refuses exports that would replace an input image or the report.
void check_export_paths(const WarpOptions& o, const BatchPlan& plan) {
  InputFiles inputs;
  if (!o.from.empty()) inputs.add(o.from);
  for (const auto* items : {&plan.todo, &plan.existing})
    for (const auto& item : *items) inputs.add(item.input);
  for (const std::string* path : {&o.export_opencv, &o.export_colmap})
    if (!path->empty() && inputs.overwritten_by(*path)) throw InputError(*path + ": the export would replace an input");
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
    std::cerr << "radmatch: --estimate: none of the "
              << neighbour_pairs(static_cast<int>(images.size()), o.estimate_pairs).size()
              << " pairs of neighbouring images gave a λ (do they overlap?)\n";
    return std::nullopt;
  }
  std::printf("estimated lambda %.6g (spread %.3g; %d of %d pairs agree, %d gave a lambda)\n", folder->lambda,
              folder->spread, folder->pairs_agreeing, folder->pairs_tried, folder->pairs_estimated);
  return folder;
}

BatchPlan plan_inputs(const char* command, const WarpOptions& o) {
  if (o.inputs.empty()) return {};
  PlanOptions po;
  po.out_dir = o.out;
  po.recursive = o.recursive;
  po.overwrite = o.overwrite;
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

int run_warp_command(const char* command, WarpDirection direction, WarpOptions o) {
  DistortionSource distortion = resolve_distortion(o);
  WarpRunOptions wo;
  wo.command = command;
  wo.out_dir = o.out;
  wo.direction = direction;
  wo.fit = *parse_fit_mode(o.fit);
  BatchOptions& bo = wo.batch;
  bo.interp = *parse_interpolation(o.interp);
  bo.jobs = o.jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bo.encode.jpeg_quality = o.quality;
  bo.encode.png_compression = o.png_compression;
  bo.overwrite = o.overwrite;
  bo.sync = o.sync;
  if (o.inputs.empty() && o.export_opencv.empty() && o.export_colmap.empty())
    throw InputError(std::string(command) + ": no input images (and no export asked for)");
  if (!o.inputs.empty() && o.out.empty()) throw InputError(std::string(command) + ": give the output folder with --out DIR");

  const BatchPlan plan = plan_inputs(command, o);
  if (o.estimate) {
    if (o.inputs.empty()) throw InputError("--estimate: give the images to estimate λ from");
    distortion.estimated = estimate_lambda(o, plan, distortion.estimate_images);
    if (!distortion.estimated) return kNoModel;
    distortion.lambda = distortion.estimated->lambda;
  }
  check_export_paths(o, plan);
  write_exports(o, distortion, plan);
  if (o.inputs.empty()) return kOk;

  ProgressBar progress(command);
  bo.on_error = [&](const std::string& line) { progress.print_line("radmatch: " + line); };
  bo.on_progress = [&](int finished, int total) { progress.update(finished, total); };
  bo.describe_error = cli_message;
  TempFileRegistry temps;
  WarpRun run;
  {
    InterruptGuard guard(&temps);
    bo.stop = &InterruptGuard::stop_flag();
    bo.temps = &temps;
    run = run_warp(plan, distortion, wo);
    progress.finish();
  }

  bool sidecar_failed = false;
  try {
    write_file_atomically(sidecar_path(wo), warp_sidecar_json(wo, distortion, plan, run).dump(2) + "\n");
  } catch (const IoError& e) {
    std::cerr << "radmatch: " << e.what() << "\n";
    sidecar_failed = true;
  }
  print_summary(command, plan, run.batch, o.out);
  if (run.batch.interrupted) return kInterruptedExit;
  if (sidecar_failed || run.output_failed()) return kIoFailure;
  if (run.input_failed(plan)) return kBadInput;
  return kOk;
}

void add_warp_command(CLI::App& app, Action& run, const char* name, WarpDirection direction) {
  const bool undistort = direction == WarpDirection::Undistort;
  auto* cmd = app.add_subcommand(
      name, undistort ? "Remove division-model distortion from images and folders of images (straight lines back)"
                      : "Apply a division-model distortion to images (the exact inverse of undistort)");
  auto o = std::make_shared<WarpOptions>();
  cmd->add_option("INPUT", o->inputs, "Images and/or folders of images (.jpg .jpeg .png .tif .tiff .bmp)");
  cmd->add_option("--out", o->out, "Output folder (created; mirrors the input tree, same names and formats)");
  cmd->add_flag("-r,--recursive", o->recursive, "Descend into subfolders");
  auto* l = cmd->add_option("--lambda", o->lambda, "Division-model λ, normalised units (negative = barrel)");
  auto* lp = cmd->add_option("--lambda-px", o->lambda_px, "λ in pixels (λ/s²)");
  auto* from = cmd->add_option("--from", o->from, "λ and centre from a pair/estimate JSON report");
  l->excludes(lp)->excludes(from);
  lp->excludes(from);
  cmd->add_option("--image", o->image, "With --from: whose distortion, image 1 or 2")->check(CLI::IsMember({1, 2}))
      ->needs(from)->capture_default_str();
  auto* center = cmd->add_option("--center", o->center, "Distortion centre X,Y in pixels (default: the image centre)")->excludes(from);
  cmd->add_option("--fit", o->fit, "crop (largest rectangle without empty pixels) | full (every source pixel) | same (source size)")
      ->check(CLI::IsMember({"crop", "full", "same"}))
      ->capture_default_str();
  cmd->add_option("--interp", o->interp, "linear | cubic | lanczos")
      ->check(CLI::IsMember({"linear", "cubic", "lanczos"}))
      ->capture_default_str();
  cmd->add_option("--quality", o->quality, "JPEG quality")->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--png-compression", o->png_compression, "PNG zlib level (lossless at every level)")
      ->check(CLI::Range(0, 9))
      ->capture_default_str();
  cmd->add_option("-j,--jobs", o->jobs, "Images processed at once (default: the number of cores)")->check(CLI::Range(1, 1024));
  cmd->add_flag("--overwrite", o->overwrite, "Replace existing outputs (default: keep them)");
  cmd->add_flag("--sync", o->sync, "fsync every output before it is renamed into place (survives power loss)");
  if (undistort) {
    auto* est = cmd->add_flag("--estimate", o->estimate,
                              "Estimate λ from the inputs: radmatch pair on neighbouring images, consensus by kernel voting");
    // The pair estimates assume the image centre as the distortion centre.
    est->excludes(l)->excludes(lp)->excludes(from)->excludes(center);
    cmd->add_option("--estimate-pairs", o->estimate_pairs, "With --estimate: neighbouring pairs used, spread over the sequence")
        ->check(CLI::Range(1, 100000))
        ->needs(est)
        ->capture_default_str();
  }
  if (undistort) cmd->add_flag("--inverse", o->inverse, "Distort instead (the same as radmatch distort)");
  cmd->add_option("--export-opencv", o->export_opencv, "Write the distortion as an OpenCV camera (YAML: K, k1 k2 k3, fit RMS)");
  cmd->add_option("--export-colmap", o->export_colmap, "Write the distortion as a COLMAP camera line (cameras.txt)");
  cmd->add_option("--colmap-model", o->colmap_model, "RADIAL | OPENCV")
      ->check(CLI::IsMember({"RADIAL", "OPENCV"}))
      ->capture_default_str();
  cmd->add_option("--focal", o->focal, "Focal length in pixels for the exports (default: nominal, the scale s)")
      ->check(CLI::PositiveNumber);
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
