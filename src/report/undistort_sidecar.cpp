#include "report/undistort_sidecar.h"

#include "io/atomic_file.h"

namespace radmatch {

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
                      {"sigma", e->sigma},
                      {"spread", e->spread},
                      {"max_gap", e->max_gap},
                      {"pairs_tried", e->pairs_tried},
                      {"pairs_estimated", e->pairs_estimated},
                      {"pairs_agreeing", e->pairs_agreeing}};
    nlohmann::json pairs = nlohmann::json::array();
    for (size_t k = 0; k < e->pairs.size(); ++k)
      pairs.push_back({{"images", {d.estimate_images[e->pairs[k].first], d.estimate_images[e->pairs[k].second]}},
                       {"lambda", e->pair_lambdas[k] ? nlohmann::json(e->pair_lambdas[k]->lambda) : nlohmann::json(nullptr)},
                       {"sigma", e->pair_lambdas[k] ? nlohmann::json(e->pair_lambdas[k]->sigma) : nlohmann::json(nullptr)}});
    j["estimated"]["pairs"] = std::move(pairs);
  }
  if (const auto& c = d.calibrated)
    j["calibrated"] = {{"method", c->method},
                       {"lambda", c->lambda},
                       {"lambda_sigma", c->lambda_sigma ? nlohmann::json(*c->lambda_sigma) : nlohmann::json(nullptr)},
                       {"focal_px", c->focal_px},
                       {"focal_determined", c->focal_determined},
                       {"focal_source", c->focal_source},
                       {"views", c->frames_read},
                       {"tracks", c->tracks},
                       {"observations", c->observations},
                       {"rms_px", c->rms_px}};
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
  if (const auto& v = run.video)
    j["video"] = {{"path", v->path},
                  {"every", v->every},
                  {"from", v->from},
                  {"to", v->to ? nlohmann::json(*v->to) : nlohmann::json(nullptr)},
                  {"frames_read", v->frames_read},
                  {"frames_failed", v->frames_failed}};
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

void write_warp_sidecar(const WarpRunOptions& options, const DistortionSource& distortion,
                        const imaging::BatchPlan& plan, const WarpRun& run) {
  write_file_atomically(sidecar_path(options), warp_sidecar_json(options, distortion, plan, run).dump(2) + "\n");
}

}  // namespace radmatch
