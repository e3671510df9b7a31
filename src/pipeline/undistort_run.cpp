#include "pipeline/undistort_run.h"

#include <algorithm>
#include <filesystem>

#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/folder_pair_lambda.h"

namespace fs = std::filesystem;

namespace radmatch {

DivisionCamera DistortionSource::camera_for(int width, int height) const {
  DivisionCamera cam = DivisionCamera::for_image(width, height, 0.0, center);
  if (report) {
    if (width != report->width || height != report->height)
      throw InputError("size " + std::to_string(width) + "x" + std::to_string(height) + " differs from image " +
                       std::to_string(report_image) + " of " + report_path + " (" + std::to_string(report->width) +
                       "x" + std::to_string(report->height) + ")");
    cam.center = report->center;
    // The report's λ is in its own normalised units (scale s_r): the same model in pixels.
    cam.lambda = report->lambda * (cam.scale * cam.scale) / (report->scale * report->scale);
  } else if (lambda_px) {
    cam.lambda = *lambda_px * cam.scale * cam.scale;
  } else {
    cam.lambda = *lambda;
  }
  if (!(cam.center.x() >= -0.5 && cam.center.y() >= -0.5 && cam.center.x() <= width - 0.5 &&
        cam.center.y() <= height - 0.5))
    throw InputError("the distortion centre lies outside the " + std::to_string(width) + "x" +
                     std::to_string(height) + " image");
  return cam;
}

std::vector<std::string> images_by_path(const imaging::BatchPlan& plan) {
  std::vector<std::string> images;
  for (const auto& item : plan.todo) images.push_back(item.input);
  for (const auto& item : plan.existing) images.push_back(item.input);
  std::sort(images.begin(), images.end());
  return images;
}

std::optional<CalibrateResult> calibrate_inputs(const std::vector<std::string>& images,
                                                const std::function<void(int done, int total)>& on_progress) {
  CalibrateOptions o;
  if (on_progress) o.progress = [&](const std::string&, int done, int total) { on_progress(done, total); };
  const auto source = open_image_list(images, o.frames);
  try {
    return calibrate(*source, images.empty() ? "" : images.front(), o);
  } catch (const MixedSizesError&) {
    return std::nullopt;  // not one camera's frames: the pairs' consensus pools per-image λ's
  }
}

std::optional<FolderLambda> estimate_inputs_lambda(const std::vector<std::string>& images,
                                                   const InputsLambdaOptions& options) {
  FolderLambdaOptions fo;
  fo.max_pairs = options.max_pairs;
  const int total = folder_pair_budget(static_cast<int>(images.size()), fo.max_pairs);  // it may stop sooner
  int finished = 0;
  const PairLambdaEstimator pair_lambda = shared_lambda_estimator(PairOptions{}, options.on_pair_failure);
  auto counted = [&](const std::string& a, const std::string& b) {
    const auto l = pair_lambda(a, b);
    if (options.on_progress) options.on_progress(++finished, total);
    return l;
  };
  return estimate_folder_lambda(images, counted, fo);
}

bool WarpRun::output_failed() const {
  if (!batch.unavailable.empty()) return true;
  return std::any_of(batch.failures.begin(), batch.failures.end(), [](const auto& f) { return f.output_side; });
}

bool WarpRun::input_failed(const imaging::BatchPlan& plan) const {
  return !plan.failed.empty() ||
         std::any_of(batch.failures.begin(), batch.failures.end(), [](const auto& f) { return !f.output_side; });
}

WarpRun run_warp(const imaging::BatchPlan& plan, const DistortionSource& distortion, const WarpRunOptions& options) {
  // The run's record must not replace the report the distortion came from.
  if (!distortion.report_path.empty()) refuse_overwriting_input(sidecar_path(options), {distortion.report_path});
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec || !fs::is_directory(options.out_dir))
    throw IoError(options.out_dir + ": cannot create the output folder: " + (ec ? ec.message() : "not a folder"));
  if (options.batch.on_error)
    for (const auto& f : plan.failed) options.batch.on_error(f.message);
  imaging::RemapTableCache tables(
      [&](int w, int h) {
        imaging::WarpSpec spec;
        spec.camera = distortion.camera_for(w, h);
        spec.direction = options.direction;
        spec.fit = options.fit;
        return spec;
      },
      options.batch.jobs);
  WarpRun run;
  run.batch = imaging::run_batch(plan.todo, tables, options.batch);
  run.sizes = tables.built();
  return run;
}

std::string sidecar_path(const WarpRunOptions& options) {
  return (fs::path(options.out_dir) / ("radmatch-" + options.command + ".json")).string();
}

}  // namespace radmatch
