#include "pipeline/undistort_run.h"

#include <algorithm>
#include <filesystem>

#include "io/errors.h"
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

std::optional<FolderLambda> estimate_inputs_lambda(const std::vector<std::string>& images,
                                                   const InputsLambdaOptions& options) {
  FolderLambdaOptions fo;
  fo.max_pairs = options.max_pairs;
  const int total = static_cast<int>(neighbour_pairs(static_cast<int>(images.size()), fo.max_pairs).size());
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

namespace {

nlohmann::json distortion_json(const DistortionSource& d) {
  nlohmann::json j;
  if (d.report) {
    j["from"] = d.report_path;
    j["image"] = d.report_image;
    j["model"] = d.report->model;
    j["lambda"] = d.report->lambda;
    j["lambda_px"] = d.report->lambda / (d.report->scale * d.report->scale);
    j["center"] = {d.report->center.x(), d.report->center.y()};
    return j;
  }
  if (const auto& e = d.estimated) {
    j["estimated"] = {{"lambda", e->lambda},
                      {"spread", e->spread},
                      {"pairs_tried", e->pairs_tried},
                      {"pairs_estimated", e->pairs_estimated},
                      {"pairs_agreeing", e->pairs_agreeing}};
    nlohmann::json pairs = nlohmann::json::array();
    for (size_t k = 0; k < e->pairs.size(); ++k)
      pairs.push_back({{"images", {d.estimate_images[e->pairs[k].first], d.estimate_images[e->pairs[k].second]}},
                       {"lambda", e->pair_lambdas[k] ? nlohmann::json(*e->pair_lambdas[k]) : nlohmann::json(nullptr)}});
    j["estimated"]["pairs"] = std::move(pairs);
  }
  if (d.lambda) j["lambda"] = *d.lambda;
  if (d.lambda_px) j["lambda_px"] = *d.lambda_px;
  j["center"] = d.center ? nlohmann::json({d.center->x(), d.center->y()}) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

nlohmann::json warp_sidecar_json(const WarpRunOptions& options, const DistortionSource& distortion,
                                 const imaging::BatchPlan& plan, const WarpRun& run) {
  const imaging::BatchResult& r = run.batch;
  nlohmann::json j;
  j["radmatch_version"] = RADMATCH_VERSION;
  j["command"] = options.command;
  j["distortion"] = distortion_json(distortion);
  j["fit"] = imaging::fit_mode_name(options.fit);
  j["interp"] = imaging::interpolation_name(options.batch.interp);
  j["jpeg_quality"] = options.batch.encode.jpeg_quality;
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& b : run.sizes) {
    const Eigen::Vector2d oc = imaging::output_center(b.spec, b.frame);
    sizes.push_back({{"input_size", {b.spec.camera.width, b.spec.camera.height}},
                     {"center", {b.spec.camera.center.x(), b.spec.camera.center.y()}},
                     {"scale", b.spec.camera.scale},
                     {"lambda", b.spec.camera.lambda},
                     {"lambda_px", b.spec.camera.lambda_px()},
                     {"output_size", {b.frame.width, b.frame.height}},
                     {"output_offset", {b.frame.offset.x(), b.frame.offset.y()}},
                     {"output_center", {oc.x(), oc.y()}},
                     {"empty_pixels", b.empty_pixels}});
  }
  j["sizes"] = std::move(sizes);
  j["done"] = r.done;
  j["skipped"] = static_cast<int>(plan.existing.size()) + r.skipped;
  nlohmann::json failed = nlohmann::json::array();
  for (const auto& f : plan.failed) failed.push_back({{"path", f.path}, {"error", f.message}});
  for (const auto& f : r.failures) failed.push_back({{"path", f.path}, {"error", f.message}});
  j["failed"] = std::move(failed);
  j["not_started"] = r.not_started;
  j["interrupted"] = r.interrupted;
  j["wall_seconds"] = r.wall_seconds;
  j["images_per_second"] = r.wall_seconds > 0 ? r.done / r.wall_seconds : 0.0;
  j["jobs"] = options.batch.jobs;
  j["stage_seconds"] = {{"read", r.seconds.read},
                        {"decode", r.seconds.decode},
                        {"table", r.seconds.table},
                        {"remap", r.seconds.remap},
                        {"encode", r.seconds.encode},
                        {"write", r.seconds.write}};
  return j;
}

}  // namespace radmatch
