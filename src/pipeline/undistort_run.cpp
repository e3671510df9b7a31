#include "pipeline/undistort_run.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "imaging/camera_calibration.h"
#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/folder_pair_lambda.h"

namespace fs = std::filesystem;

namespace radmatch {

DivisionCamera DistortionSource::camera_for(int width, int height) const {
  if (const auto why = imaging::calibration_size_mismatch(center ? center_size : std::nullopt, width, height))
    throw InputError("size " + *why + " (--center)");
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

std::optional<CalibrateResult> calibrate_inputs(const std::vector<std::string>& images, std::optional<BoardSize> board,
                                                const std::function<void(int done, int total)>& on_progress) {
  CalibrateOptions o;
  o.board = board;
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

namespace {

void create_output_folder(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir))
    throw IoError(out_dir + ": cannot create the output folder: " + (ec ? ec.message() : "not a folder"));
}

imaging::RemapTableCache warp_tables(const DistortionSource& distortion, const WarpRunOptions& options) {
  return imaging::RemapTableCache(
      [&](int w, int h) {
        imaging::WarpSpec spec;
        spec.camera = distortion.camera_for(w, h);
        spec.direction = options.direction;
        spec.fit = options.fit;
        return spec;
      },
      options.batch.jobs);
}

void add_batch(imaging::BatchResult& total, imaging::BatchResult&& part) {
  total.done += part.done;
  total.skipped += part.skipped;
  total.not_started += part.not_started;
  for (auto& f : part.failures) total.failures.push_back(std::move(f));
  total.interrupted = total.interrupted || part.interrupted;
  if (total.unavailable.empty()) total.unavailable = part.unavailable;
  total.seconds.read += part.seconds.read;
  total.seconds.decode += part.seconds.decode;
  total.seconds.table += part.seconds.table;
  total.seconds.remap += part.seconds.remap;
  total.seconds.encode += part.seconds.encode;
  total.seconds.write += part.seconds.write;
}

}  // namespace

WarpRun run_warp(const imaging::BatchPlan& plan, const DistortionSource& distortion, const WarpRunOptions& options) {
  // The run's record must not replace the report the distortion came from.
  if (!distortion.report_path.empty()) refuse_overwriting_input(sidecar_path(options), {distortion.report_path});
  create_output_folder(options.out_dir);
  if (options.batch.on_error)
    for (const auto& f : plan.failed) options.batch.on_error(f.message);
  imaging::RemapTableCache tables = warp_tables(distortion, options);
  WarpRun run;
  run.batch = imaging::run_batch(plan.todo, tables, options.batch);
  run.sizes = tables.built();
  return run;
}

std::string video_frame_output(const std::string& video, int frame, const std::string& extension,
                               const std::string& out_dir) {
  char number[16];
  std::snprintf(number, sizeof number, "_%06d.", frame);
  return (fs::path(out_dir) / (fs::path(video).stem().string() + number + extension)).string();
}

WarpRun run_video_warp(const std::string& video, const FrameSelection& frames, const std::string& extension,
                       const DistortionSource& distortion, const WarpRunOptions& options) {
  if (!distortion.report_path.empty()) refuse_overwriting_input(sidecar_path(options), {distortion.report_path});
  const auto source = open_frames(video, frames);
  if (!source->is_video()) throw InputError(video + ": not a video");
  create_output_folder(options.out_dir);
  imaging::RemapTableCache tables = warp_tables(distortion, options);
  const auto start = std::chrono::steady_clock::now();
  WarpRun run;
  run.video = VideoWarp{video, source->every(), frames.from, frames.to, 0, 0};
  // Frames are decoded here, one at a time, and warped, encoded and written by the batch's
  // workers a chunk at a time: memory stays at a few frames whatever the clip's length.
  const size_t chunk = static_cast<size_t>(std::max(1, options.batch.jobs)) * 4;
  const std::optional<int> total = source->frame_count();
  std::vector<imaging::BatchItem> items;
  imaging::BatchOptions bo = options.batch;
  bo.on_progress = nullptr;
  auto flush = [&] {
    if (items.empty()) return;
    add_batch(run.batch, imaging::run_batch(items, tables, bo));
    items.clear();
    if (options.batch.on_progress) {
      // frame_count counts every frame; the selection keeps about one in `every`.
      const int expected = total ? std::max(run.video->frames_read, (*total - frames.from) / run.video->every) : 0;
      options.batch.on_progress(run.video->frames_read, expected);
    }
  };
  while (!run.batch.interrupted && run.batch.unavailable.empty()) {
    if (options.batch.stop && options.batch.stop->load()) {
      run.batch.interrupted = true;
      break;
    }
    std::optional<LoadedImage> frame = source->next();
    if (!frame) break;
    ++run.video->frames_read;
    items.push_back({frame->path, video_frame_output(video, source->index(), extension, options.out_dir),
                     std::move(frame->colour)});
    if (items.size() >= chunk) flush();
  }
  flush();
  run.video->frames_failed = source->failed_frames();
  run.batch.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.sizes = tables.built();
  return run;
}

std::string sidecar_path(const WarpRunOptions& options) {
  return (fs::path(options.out_dir) / ("radmatch-" + options.command + ".json")).string();
}

}  // namespace radmatch
