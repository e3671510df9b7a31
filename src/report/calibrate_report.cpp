#include "report/calibrate_report.h"

#include "report/report.h"

namespace radmatch {

namespace {

nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

}  // namespace

nlohmann::json calibrate_report_json(const CalibrateResult& r) {
  nlohmann::json j;
  j["report_version"] = kReportVersion;
  j["radmatch_version"] = RADMATCH_VERSION;
  j["command"] = "calibrate";
  j["input"] = r.input;
  j["input_kind"] = r.video ? "video" : "folder";
  j["image"] = {{"width", r.frame.width},
                {"height", r.frame.height},
                {"center", {r.frame.center.x(), r.frame.center.y()}},
                {"scale", r.frame.scale}};
  j["every"] = r.every;
  j["method"] = r.method;
  j["frames_read"] = r.frames_read;
  j["frames_failed"] = r.frames_failed;
  j["pairs_verified"] = r.pairs_verified;
  j["pairs_failed"] = r.pairs_failed;
  j["tracks"] = r.tracks;
  j["observations"] = r.observations;
  j["track_observations"] = r.track_observations;
  j["median_track_motion_px"] = r.median_motion_px;
  j["found"] = r.found;
  if (!r.found) j["failure"] = r.failure;
  j["lambda"] = r.lambda;
  j["lambda_px"] = r.lambda_px();
  j["lambda_sigma"] = optional_number(r.lambda_sigma);
  j["lambda_sigma_parts"] = {{"covariance", optional_number(r.lambda_sigma_covariance)},
                             {"fit", optional_number(r.lambda_sigma_fit)},
                             {"spread", optional_number(r.lambda_sigma_spread)}};
  j["lambda_determined"] = r.lambda_determined;
  if (!r.lambda_determined) j["lambda_reason"] = r.reason;
  j["halves"] = nlohmann::json();
  if (r.halves_lambda)
    j["halves"] = {{"lambda", {(*r.halves_lambda)[0], (*r.halves_lambda)[1]}},
                   {"lambda_sigma", {(*r.halves_sigma)[0], (*r.halves_sigma)[1]}}};
  j["focal_px"] = r.focal_px;
  j["focal_sigma_px"] = optional_number(r.focal_sigma_px);
  j["focal_source"] = r.focal_source;
  j["focal_determined"] = r.focal_determined;
  j["center"] = {r.centre_px.x(), r.centre_px.y()};
  j["center_fitted"] = r.centre_fitted;
  j["center_sigma_px"] = r.centre_sigma_px ? nlohmann::json({r.centre_sigma_px->x(), r.centre_sigma_px->y()})
                                           : nlohmann::json();
  j["rms_px"] = r.rms_px;
  j["windows"] = nlohmann::json::array();
  for (const auto& w : r.windows) {
    nlohmann::json jw = {{"first_view", w.first_view}, {"views", w.views},   {"placed", w.placed},
                         {"tracks", w.tracks},         {"observations", w.observations},
                         {"track_observations", w.track_observations}};
    if (w.failure.empty()) {
      jw["lambda"] = w.lambda;
      jw["lambda_sigma"] = optional_number(w.lambda_sigma);
      jw["focal_px"] = w.focal * r.frame.scale;
      jw["rms_px"] = w.rms_px;
      jw["motion"] = w.rotation_only ? "rotation" : "general";
    } else {
      jw["failure"] = w.failure;
    }
    j["windows"].push_back(jw);
  }
  j["views"] = nlohmann::json::array();
  for (const auto& v : r.views)
    j["views"].push_back({{"name", v.name},
                          {"frame", v.frame},
                          {"used", v.used},
                          {"observations", v.observations},
                          {"rms_px", v.rms_px},
                          {"matches_next", v.matches_next},
                          {"board_corners", v.board_corners}});
  j["pooled"] = nlohmann::json();
  if (r.pooled) {
    const PooledLambda& p = *r.pooled;
    nlohmann::json jp = {{"found", p.found},
                         {"lambda", p.lambda},
                         {"lambda_sigma", optional_number(p.lambda_sigma)},
                         {"lambda_sigma_parts",
                          {{"fit", optional_number(p.lambda_sigma_fit)},
                           {"center", optional_number(p.lambda_sigma_centre)},
                           {"spread", optional_number(p.lambda_sigma_spread)}}},
                         {"scatter_ratio", optional_number(p.scatter_ratio)},
                         {"lambda_determined", p.lambda_determined},
                         {"pairs_used", p.pairs_used},
                         {"correspondences", p.correspondences},
                         {"rms_px", p.rms_px}};
    if (!p.found) jp["failure"] = p.failure;
    else if (!p.lambda_determined) jp["lambda_reason"] = p.reason;
    jp["pairs"] = nlohmann::json::array();
    for (const auto& pe : p.pairs) {
      nlohmann::json q = {{"views", {pe.view1, pe.view2}},
                          {"model", model_kind_name(pe.kind)},
                          {"correspondences", pe.correspondences},
                          {"inliers", pe.inliers},
                          {"lambda_alone", optional_number(pe.lambda_alone)},
                          {"lambda_sigma_alone", optional_number(pe.lambda_sigma_alone)},
                          {"used", pe.used}};
      if (!pe.used) q["failure"] = pe.failure;
      jp["pairs"].push_back(q);
    }
    j["pooled"] = jp;
  }
  j["timing_ms"] = timing_json(r.timing_ms);
  return j;
}

}  // namespace radmatch
