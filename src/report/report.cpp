#include "report/report.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <iostream>

#include "io/atomic_file.h"
#include "io/errors.h"

namespace radmatch {
namespace {

nlohmann::json model_json(const ModelEstimate& m) {
  nlohmann::json mj = {{"matrix", matrix_to_json(m.matrix)},
                       {"lambda", {m.lambda1, m.lambda2}},
                       {"lambda_px", {m.lambda_px1, m.lambda_px2}},
                       {"solver", m.solver},
                       {"pinhole_search", m.pinhole_search.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.pinhole_search)},
                       {"inliers", m.inliers},
                       {"rms_px", m.rms_px},
                       {"threshold_px", m.threshold_px},
                       {"iterations", m.iterations},
                       {"inlier_indices", m.inlier_indices},
                       {"influential_indices", m.influential_indices}};
  if (m.rms_px_initial) mj["rms_px_initial"] = *m.rms_px_initial;
  if (m.inliers_initial) mj["inliers_initial"] = *m.inliers_initial;
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  if (m.separate_test) {
    const DistortionTest& t = *m.separate_test;
    mj["separate_test"] = {{"shared_cost_px2", finite_or_null(t.pinhole_cost)},
                           {"separate_cost_px2", t.distortion_cost},
                           {"penalty_px2", t.penalty},
                           {"lambda_difference_sigmas",
                            t.lambda_difference_sigmas ? finite_or_null(*t.lambda_difference_sigmas) : nlohmann::json(nullptr)},
                           {"kept", t.distortion_kept ? "separate" : "shared"}};
  }
  const LambdaCertainty& c = m.lambda_certainty;
  mj["lambda_sigma"] = c.sigma ? nlohmann::json::array({finite_or_null(c.sigma->x()), finite_or_null(c.sigma->y())})
                               : nlohmann::json(nullptr);
  if (c.sigma_center)
    mj["lambda_sigma_center"] =
        nlohmann::json::array({finite_or_null(c.sigma_center->x()), finite_or_null(c.sigma_center->y())});
  auto pair_json = [&](const Eigen::Vector2d& v) { return nlohmann::json::array({finite_or_null(v.x()), finite_or_null(v.y())}); };
  if (c.sigma_fit) mj["lambda_sigma_fit"] = pair_json(*c.sigma_fit);
  if (c.sigma_center_images)
    mj["lambda_sigma_center_images"] = nlohmann::json::array(
        {pair_json(c.sigma_center_images->row(0).transpose()), pair_json(c.sigma_center_images->row(1).transpose())});
  if (c.sigma_misfit) mj["lambda_sigma_misfit"] = pair_json(*c.sigma_misfit);
  if (c.sigma_misfit) mj["lambda_radial_term"] = {{"mu", c.radial_mu}, {"mu_sigma", c.radial_mu_sigma}};
  mj["lambda_determined"] = c.determined;
  if (!c.determined) mj["lambda_not_determined_because"] = c.reason;
  if (m.distortion_test)
    mj["distortion_test"] = {{"pinhole_cost_px2", m.distortion_test->pinhole_cost},
                             {"distortion_cost_px2", m.distortion_test->distortion_cost},
                             {"penalty_px2", m.distortion_test->penalty},
                             {"kept", m.distortion_test->distortion_kept ? "distortion" : "pinhole"}};
  if (const auto& e = m.essential) {
    // The E family: "matrix" is E, the F it implies beside it.
    mj["F"] = mj["matrix"];
    mj["matrix"] = matrix_to_json(e->E);
    mj["R"] = matrix_to_json(e->R);
    mj["t"] = {e->t.x(), e->t.y(), e->t.z()};
    mj["rotation_deg"] = e->rotation_deg;
    mj["translation_direction"] = {{"baseline", {e->baseline.x(), e->baseline.y(), e->baseline.z()}},
                                   {"azimuth_deg", e->azimuth_deg},
                                   {"elevation_deg", e->elevation_deg}};
    mj["focal_px"] = {e->focal_px.x(), e->focal_px.y()};
    mj["inliers_in_front"] = e->in_front;
  }
  return mj;
}

}  // namespace

nlohmann::json timing_json(const StageTimes& timing) {
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, ms] : timing) t[stage] = ms;
  return t;
}

nlohmann::json matrix_to_json(const Eigen::Matrix3d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return rows;
}

nlohmann::json estimate_report_json(const TwoViewEstimate& e, const ReportContext& context) {
  nlohmann::json j;
  j["report_version"] = kReportVersion;
  j["radmatch_version"] = RADMATCH_VERSION;
  j["command"] = context.command;
  j["images"] = nlohmann::json::array();
  for (const auto& im : e.images)
    j["images"].push_back({{"path", im.path},
                           {"width", im.width},
                           {"height", im.height},
                           {"center", {im.center.x(), im.center.y()}},
                           {"scale", im.scale}});
  j["distortion"] = distortion_mode_name(e.distortion);
  // --rig: two cameras; with a shared λ, one λ is assumed for both.
  if (e.rig)
    j["rig"] = {{"cameras", 2},
                {"shared_lambda_assumed", e.distortion == DistortionMode::Shared},
                {"source", e.cameras_evidence.empty() ? "option" : "exif"}};
  // One camera or two, when EXIF decided it: what it said.
  if (!e.cameras_evidence.empty())
    j["cameras"] = {{"count", e.rig ? 2 : 1}, {"source", "exif"}, {"evidence", e.cameras_evidence}};
  j["lambda_selection"] = lambda_selection_name(e.lambda_selection);
  j["sampling"] = sampling_name(e.sampling);
  j["models"] = nlohmann::json::object();
  for (const auto& [kind, m] : e.models) {
    j["models"][e.kind_name(kind)] = model_json(m);
    if (m.essential) j["models"][e.kind_name(kind)]["focal_source"] = e.focal_source;
    if (m.voted_lambda) j["voted_lambda"][e.kind_name(kind)] = {m.voted_lambda->x(), m.voted_lambda->y()};
  }
  for (const auto& [kind, why] : e.failures) j["failures"][e.kind_name(kind)] = why;
  j["seed_score"] = e.seed_score ? nlohmann::json(*e.seed_score) : nlohmann::json(nullptr);
  if (e.selection) {
    j["selected_model"] = e.kind_name(e.selection->kind);
    j["selection_reason"] = e.selection->reason;
  }
  if (const auto& sm = e.second_motion) {
    j["second_motion"] = {{"remaining_matches", sm->remaining},
                          {"H", sm->model ? model_json(*sm->model) : nlohmann::json(nullptr)}};
    if (!sm->model) j["second_motion"]["failure"] = sm->failure;
  }
  if (const auto l = e.lens_lambda())
    j["lens_lambda"] = {{"lambda", {l->lambda.x(), l->lambda.y()}},
                        {"lambda_sigma", {l->sigma.x(), l->sigma.y()}},
                        {"source", l->source}};
  else
    j["lens_lambda"] = nullptr;
  nlohmann::json mj = nlohmann::json::array();
  for (const auto& m : e.matches) mj.push_back({m.x1.x(), m.x1.y(), m.x2.x(), m.x2.y()});
  j["matches"] = std::move(mj);
  j["timing_ms"] = timing_json(e.timing_ms);
  if (!e.found) j["error"] = e.failure;
  if (context.matches_file) {
    j["matches_file"] = *context.matches_file;
    j["dropped_lines"] = context.dropped_lines;
  }
  if (context.undistorted_images) j["undistorted_images"] = *context.undistorted_images;
  return j;
}

nlohmann::json pair_report_json(const PairOutcome& p, const ReportContext& context) {
  nlohmann::json j = estimate_report_json(p.estimate(), context);
  const PairAttempt& r = p.result;
  j["matcher"] = matcher_name(r.matcher);
  j["matcher_requested"] = matcher_name(p.matcher_requested);
  j["keypoints"] = {r.k1.size(), r.k2.size()};
  j["putative_matches"] = r.putative.size();
  j["putative_matches_before_consensus"] = r.raw_putative;
  j["inlier_coverage"] = r.coverage();
  j["exif_orientation"] = p.exif_orientation;
  j["exif_focal_35mm"] = nlohmann::json::array();
  for (const auto& f : p.exif_focal_35mm) j["exif_focal_35mm"].push_back(f ? nlohmann::json(*f) : nlohmann::json(nullptr));
  j["source_depth_bits"] = p.source_depth_bits;
  if (p.ncc_window) j["ncc_window"] = *p.ncc_window;
  if (r.guided_matches >= 0)
    j["guided"] = {{"matches", r.guided_matches}, {"inliers_before", r.inliers_before_guided}};
  if (!r.guided_skipped.empty()) j["guided_skipped"] = r.guided_skipped;
  if (const auto& c = p.coarse_motion)
    j["ncc_coarse_motion"] = {{"found", c->found},
                              {"factor", c->factor},
                              {"matches", c->matches},
                              {"anchors", c->anchors},
                              {"similarity_inliers", c->similarity_inliers},
                              {"shift_px", {c->shift_x, c->shift_y}},
                              {"rotation_deg", c->rotation_deg},
                              {"scale", c->scale}};
  if (!p.abandoned.empty()) {
    const PairAttempt& at = p.abandoned.back();
    j["abandoned_attempt"] = {{"matcher", matcher_name(at.matcher)},
                              {"keypoints", {at.k1.size(), at.k2.size()}},
                              {"putative_matches", at.putative.size()},
                              {"verified", at.verified()},
                              {"coverage", at.coverage()},
                              {"reason", p.fallback_reason}};
  }
  j["timing_ms"] = timing_json(p.timing_ms);
  return j;
}

namespace {
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double number_or_nan(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; }
}  // namespace

namespace {
std::string list_hash_hex(uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}
}  // namespace

nlohmann::json rank_row_json(const RankRow& row) {
  nlohmann::json j = row.outcome && row.error.empty()
                         ? pair_report_json(*row.outcome, ReportContext("rank"))
                         : nlohmann::json{{"command", "rank"}, {"images", {row.image1, row.image2}}, {"error", row.error}};
  // The row as ranked, enough to merge shards into one ranking (rank --merge).
  j["rank"] = {{"images", {row.image1, row.image2}},
               {"score", finite_or_null(row.score)},
               {"f_inliers", row.f_inliers},
               {"h_inliers", row.h_inliers},
               {"lambda", {finite_or_null(row.lambda1), finite_or_null(row.lambda2)}},
               {"lambda_from",
                {{"model", row.lambda_model.empty() ? nlohmann::json() : nlohmann::json(row.lambda_model)},
                 {"threshold_px", finite_or_null(row.lambda_threshold_px)},
                 {"sigma", {finite_or_null(row.lambda_sigma1), finite_or_null(row.lambda_sigma2)}},
                 {"not_determined_because",
                  row.lambda_reason.empty() ? nlohmann::json() : nlohmann::json(row.lambda_reason)}}},
               {"tier", row.tier},
               {"min_inliers", row.min_inliers},
               {"position", row.position},
               {"pairs", row.total_pairs},
               {"list", list_hash_hex(row.list_hash)},
               {"similarity", finite_or_null(row.similarity)}};
  return j;
}

RankRow rank_row_from_json(const nlohmann::json& report, const std::string& source) {
  try {
    const nlohmann::json& k = report.at("rank");
    RankRow r;
    r.image1 = k.at("images").at(0).get<std::string>();
    r.image2 = k.at("images").at(1).get<std::string>();
    if (report.contains("error")) r.error = report.at("error").get<std::string>();
    r.score = number_or_nan(k.at("score"));
    r.f_inliers = k.at("f_inliers").get<int>();
    r.h_inliers = k.at("h_inliers").get<int>();
    r.lambda1 = number_or_nan(k.at("lambda").at(0));
    r.lambda2 = number_or_nan(k.at("lambda").at(1));
    if (k.contains("lambda_from")) {  // reports of versions before it: none
      const nlohmann::json& from = k.at("lambda_from");
      if (!from.at("model").is_null()) r.lambda_model = from.at("model").get<std::string>();
      r.lambda_threshold_px = number_or_nan(from.at("threshold_px"));
      r.lambda_sigma1 = number_or_nan(from.at("sigma").at(0));
      r.lambda_sigma2 = number_or_nan(from.at("sigma").at(1));
      if (!from.at("not_determined_because").is_null())
        r.lambda_reason = from.at("not_determined_because").get<std::string>();
    }
    r.tier = k.at("tier").get<int>();
    r.min_inliers = k.at("min_inliers").get<int>();
    r.position = k.at("position").get<int>();
    r.total_pairs = k.at("pairs").get<int>();
    // Reports of versions before the list fingerprint: 0 (merge only with each other).
    if (k.contains("list")) r.list_hash = std::stoull(k.at("list").get<std::string>(), nullptr, 16);
    r.similarity = k.contains("similarity") ? number_or_nan(k.at("similarity")) : NAN;
    r.scored = r.tier < 2;
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not a rank report with its rank block (" + e.what() + ")");
  } catch (const std::logic_error&) {  // std::stoull
    throw InputError(source + ": not a rank report with its rank block (its list fingerprint is not hexadecimal)");
  }
}

void write_report(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return;
  const std::string text = report.dump(2) + "\n";
  if (path == "-")
    std::cout << text;
  else
    write_file_atomically(path, text);
}

}  // namespace radmatch
