// estimate_two_view (estimate_pipeline.h): the correspondences normalised, each family asked for
// (estimate_family.cpp), the H check of E, the seed score and the choice of model
// (model_selection.cpp), the second motion (second_motion.cpp); the report's model of a family,
// and PROSAC's order of the match scores.
#include "pipeline/estimate_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "geometry/matrix3.h"
#include "io/errors.h"
#include "pipeline/lambda_checks.h"
#include "pipeline/two_view_stages.h"
#include "solvers/relative_pose.h"

namespace radmatch {
namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

// The E family's E, R, t from the refined F of the lifted points: E = K2ᵀ F K1, the pose the
// cheirality of the inliers picks (solvers/relative_pose.h), E reported as [t]×R.
EssentialEstimate essential_of(const FamilyResult& r, const TwoViewData& d, const Eigen::Vector2d& focal,
                               const EstimateOptions& o) {
  EssentialEstimate e;
  e.focal_px = Eigen::Vector2d(*o.focal1_px, *o.focal2_px);
  const Eigen::Matrix3d E = essential_from_fundamental(r.model.M, focal.x(), focal.y());
  std::vector<Eigen::Vector3d> rays1, rays2;
  for (int i : r.inliers) {
    const Eigen::Vector2d &a = d.x1[i], &b = d.x2[i];
    rays1.emplace_back(a.x() / focal.x(), a.y() / focal.x(), 1.0 + r.model.lambda1 * a.squaredNorm());
    rays2.emplace_back(b.x() / focal.y(), b.y() / focal.y(), 1.0 + r.model.lambda2 * b.squaredNorm());
  }
  RelativePose pose;
  e.in_front = pose_from_essential(E, rays1, rays2, &pose);
  e.R = pose.R;
  e.t = pose.t;
  e.E = skew(e.t) * e.R;
  if (e.E.norm() > 0) e.E /= e.E.norm();
  e.rotation_deg = std::acos(std::clamp(0.5 * (e.R.trace() - 1.0), -1.0, 1.0)) * 180.0 / M_PI;
  e.baseline = -(e.R.transpose() * e.t);
  if (e.baseline.norm() > 0) e.baseline.normalize();
  e.azimuth_deg = std::atan2(e.baseline.x(), e.baseline.z()) * 180.0 / M_PI;
  e.elevation_deg = std::asin(std::clamp(-e.baseline.y(), -1.0, 1.0)) * 180.0 / M_PI;
  return e;
}

}  // namespace

ModelEstimate to_model_estimate(const FamilyResult& r, ModelKind kind, const EstimateOptions& o, const ImageInfo& a,
                                const ImageInfo& b) {
  ModelEstimate m;
  m.matrix = r.model.M;
  m.lambda1 = r.model.lambda1;
  m.lambda2 = r.model.lambda2;
  m.lambda_px1 = a.lambda_px(r.model.lambda1);
  m.lambda_px2 = b.lambda_px(r.model.lambda2);
  m.solver = r.solver;
  m.pinhole_search = r.pinhole_search;
  m.inliers = static_cast<int>(r.inliers.size());
  m.inlier_indices = r.inliers;
  m.influential_indices = r.influential;
  m.rms_px = r.rms_final;
  if (r.refined) {
    m.rms_px_initial = r.rms_initial;
    m.inliers_initial = r.inliers_initial;
  }
  m.threshold_px = o.threshold.of(kind);
  m.iterations = r.iterations;
  m.distortion_test = r.distortion_test;
  m.separate_test = r.separate_test;
  m.voted_lambda = r.voted_lambda;
  m.lambda_certainty = r.lambda;
  return m;
}

std::vector<int> quality_order(const std::vector<double>& scores, uint64_t seed) {
  for (size_t i = 0; i < scores.size(); ++i)
    if (!std::isfinite(scores[i]))
      throw InputError(std::string("score of correspondence ") + std::to_string(i) + " is not a finite number");
  if (scores.empty() || std::all_of(scores.begin(), scores.end(), [&](double s) { return s == scores[0]; }))
    return {};
  std::vector<int> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  // Ties (coarse scores) in a random order: in input order they could be one corner of the
  // image (matches listed by keypoint), and PROSAC's first samples would all come from there.
  std::mt19937_64 rng(seed ^ 0x5bd1e9955bd1e995ull);
  for (size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  return order;
}

TwoViewData normalised_data(const EstimateInput& in) {
  TwoViewData data;
  data.s1 = in.image1.scale;
  data.s2 = in.image2.scale;
  for (size_t i = 0; i < in.x1.size(); ++i) {
    data.x1.push_back((in.x1[i] - in.image1.center) / in.image1.scale);
    data.x2.push_back((in.x2[i] - in.image2.center) / in.image2.scale);
  }
  return data;
}

TwoViewEstimate estimate_two_view(const EstimateInput& in, const EstimateOptions& o) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  TwoViewEstimate out;
  TwoViewEstimate& rep = out;
  rep.images = {in.image1, in.image2};
  const TwoViewData data = normalised_data(in);
  for (size_t i = 0; i < in.x1.size(); ++i) rep.matches.push_back({in.x1[i], in.x2[i]});
  const DistortionMode mode = o.distortion.value_or(default_distortion(in.image1, in.image2));
  rep.distortion = mode;
  rep.rig = o.rig;
  rep.same_camera = o.same_camera;
  rep.cameras_evidence = o.cameras_evidence;
  rep.lambda_selection = o.lambda_selection;
  if (!in.scores.empty() && in.scores.size() != in.x1.size())
    throw InputError("EstimateInput: " + std::to_string(in.scores.size()) + " scores for " +
                     std::to_string(in.x1.size()) + " correspondences");
  const std::vector<int> order = quality_order(in.scores, o.ransac.seed);
  rep.sampling = order.empty() ? Sampling::Uniform : Sampling::Prosac;
  if (o.essential()) {
    rep.focal_px = Eigen::Vector2d(*o.focal1_px, *o.focal2_px);
    rep.focal_source = o.focal_source;
  }

  auto run = [&](ModelKind kind, const std::vector<int>& subset) {
    const auto t = std::chrono::steady_clock::now();
    FamilyResult r = estimate_family(data, subset, kind, mode, o, order);
    rep.timing_ms.emplace_back(std::string("estimate_") + rep.kind_name(kind), elapsed_ms(t));
    if (r.found) {
      rep.models[kind] = to_model_estimate(r, kind, o, in.image1, in.image2);
      if (const auto focal = essential_focal(o, data, kind))
        rep.models[kind].essential = essential_of(r, data, *focal, o);
    } else
      rep.failures[kind] = r.failure;
    return r;
  };

  if (static_cast<int>(data.size()) < o.min_correspondences) {
    out.failure = "too few matches: " + std::to_string(data.size()) + ", fewer than the " +
                  std::to_string(o.min_correspondences) + " asked for";
    rep.timing_ms.emplace_back("total", elapsed_ms(start));
    return out;
  }
  std::vector<std::string> failures;
  if (o.model == ModelRequest::F || o.model == ModelRequest::E || o.model == ModelRequest::H) {
    const ModelKind kind = o.model == ModelRequest::H ? ModelKind::H : ModelKind::F;
    const FamilyResult r = run(kind, {});
    out.found = r.found;
    if (!r.found) out.failure = r.failure;
    // E alone: its λ is cross-checked against an H among its inliers, as in auto (the H is
    // not reported). On a real fisheye whose camera mostly turns, E alone reported λ −0.164 ±
    // 0.006 and 0 ± 0.007 against a calibrated −0.394; the H check refuses both.
    if (o.model == ModelRequest::E && r.found) {
      // An H with fewer than kDominantPlane of E's inliers leaves E's λ as it is (lambda_checks.h),
      // so its search stops once no such H is likely: on general scenes the full search cost
      // 9× the E estimate itself.
      EstimateOptions ho = o;
      ho.ransac.h_min_inliers_of_interest =
          std::max(o.ransac.h_min_inliers_of_interest, static_cast<int>(std::ceil(kDominantPlane * r.inliers.size())));
      const auto t = std::chrono::steady_clock::now();
      const FamilyResult h = estimate_family(data, r.inliers, ModelKind::H, mode, ho, order);
      rep.timing_ms.emplace_back("estimate_H_check", elapsed_ms(t));
      if (h.found) {
        ModelEstimate hm = to_model_estimate(h, ModelKind::H, o, in.image1, in.image2);
        cross_check_with_h(rep, hm, static_cast<double>(h.inliers.size()) / r.inliers.size(), o);
      }
    }
  } else {
    // Both (Kukelova et al. 2015 §5.2.2): F on all correspondences, then H among F's inliers.
    const FamilyResult f = run(ModelKind::F, {});
    const FamilyResult h = run(ModelKind::H, f.found ? f.inliers : std::vector<int>{});
    if (f.found && h.found) {
      rep.seed_score = static_cast<double>(h.inliers.size()) / f.inliers.size();
      cross_check_with_h(rep, rep.models.at(ModelKind::H), *rep.seed_score, o);
    }
    if (o.model == ModelRequest::FH) {
      out.found = f.found;
      if (!f.found) out.failure = f.failure;
    } else {
      select_model(rep, f.found, h.found, o);
      out.found = rep.selection.has_value();
      if (!out.found) out.failure = f.failure + "; " + h.failure;
    }
  }
  if (out.found && o.second_motion && mode != DistortionMode::None) {
    const auto t = std::chrono::steady_clock::now();
    search_second_motion(data, mode, o, order, rep);
    if (rep.second_motion) rep.timing_ms.emplace_back("estimate_second_motion", elapsed_ms(t));
  }
  rep.timing_ms.emplace_back("total", elapsed_ms(start));
  return out;
}

}  // namespace radmatch
