#include "report/report.h"

namespace radmatch {

nlohmann::json matrix_to_json(const Eigen::Matrix3d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return rows;
}

nlohmann::json Report::to_json() const {
  nlohmann::json j;
  j["report_version"] = kReportVersion;
  j["radmatch_version"] = RADMATCH_VERSION;
  j["command"] = command;
  j["images"] = nlohmann::json::array();
  for (const auto& im : images)
    j["images"].push_back({{"path", im.path},
                           {"width", im.width},
                           {"height", im.height},
                           {"center", {im.center.x(), im.center.y()}},
                           {"scale", im.scale}});
  j["models"] = nlohmann::json::object();
  for (const auto& [kind, m] : models) {
    nlohmann::json mj = {{"matrix", matrix_to_json(m.matrix)},
                         {"lambda", {m.lambda1, m.lambda2}},
                         {"lambda_px", {m.lambda_px1, m.lambda_px2}},
                         {"solver", m.solver},
                         {"inliers", m.inliers},
                         {"rms_px", m.rms_px},
                         {"threshold_px", m.threshold_px},
                         {"iterations", m.iterations},
                         {"inlier_indices", m.inlier_indices}};
    if (m.rms_px_initial) mj["rms_px_initial"] = *m.rms_px_initial;
    if (m.inliers_initial) mj["inliers_initial"] = *m.inliers_initial;
    if (m.distortion_test)
      mj["distortion_test"] = {{"pinhole_cost_px2", m.distortion_test->pinhole_cost},
                               {"distortion_cost_px2", m.distortion_test->distortion_cost},
                               {"penalty_px2", m.distortion_test->penalty},
                               {"kept", m.distortion_test->distortion_kept ? "distortion" : "pinhole"}};
    j["models"][kind] = std::move(mj);
  }
  j["seed_score"] = seed_score ? nlohmann::json(*seed_score) : nlohmann::json(nullptr);
  if (selected_model) {
    j["selected_model"] = *selected_model;
    j["selection_reason"] = selection_reason.value_or("");
  }
  nlohmann::json mj = nlohmann::json::array();
  for (const auto& m : matches) mj.push_back({m.x1.x(), m.x1.y(), m.x2.x(), m.x2.y()});
  j["matches"] = std::move(mj);
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, ms] : timing_ms) t[stage] = ms;
  j["timing_ms"] = std::move(t);
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

}  // namespace radmatch
