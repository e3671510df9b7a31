// Guided re-matching (PairOptions::guided, pair_stages.h): after a SIFT model, correlation
// matches of Harris corners near where the model moves them, and the pair estimated once more.
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "geometry/pixel_error.h"
#include "pipeline/lambda_checks.h"
#include "pipeline/pair_stages.h"
#include "solvers/registry.h"

namespace radmatch {
namespace {

// H maps each neighbourhood too: image 1's windows resampled by the inverse of the H's local
// affine map there (the transfer's Jacobian through both distortions, in closed form:
// pixel_error.h's transfer_jacobian by the undistortion's ∂P/∂x) wherever patch_warp_matters,
// so that they compare with image 2's unwarped windows. None when no window needs it.
std::optional<NccPatches> h_guided_templates(const NccPatches& p1, const std::vector<Keypoint>& k1,
                                             const Eigen::Matrix3d& H, double l1, double l2, const ImageFrame& f1,
                                             const ImageFrame& f2) {
  std::vector<Eigen::Matrix2d> warps(k1.size(), Eigen::Matrix2d::Identity());
  bool any = false;
  for (size_t i = 0; i < k1.size(); ++i) {
    const Eigen::Vector2d x = f1.normalize(k1[i].px);
    pixel_error_detail::TransferJacobian t;
    if (!pixel_error_detail::transfer_jacobian(H, x, l1, l2, &t)) continue;
    // P = (x/d, 1), d = 1 + λ1|x|²: ∂(x/d)/∂x = I/d − 2λ1 x xᵀ/d².
    const double d = 1.0 + l1 * x.squaredNorm();
    const Eigen::Matrix2d dP_dx = Eigen::Matrix2d::Identity() / d - (2.0 * l1 / (d * d)) * x * x.transpose();
    const Eigen::Matrix2d A = (f2.scale / f1.scale) * (t.dy_dq * H.leftCols<2>() * dP_dx);
    if (!A.allFinite()) continue;
    const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(A).singularValues();
    if (!(sv.y() > 0.25 && sv.x() < 4.0) || A.determinant() <= 0.0) continue;  // not a plausible local map
    if (!patch_warp_matters(A)) continue;
    warps[i] = A.inverse();
    any = true;
  }
  if (!any) return std::nullopt;
  return warp_ncc_templates(p1, k1, warps);
}

}  // namespace

void guided_rematch(PairAttempt* at, const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o,
                    const EstimateOptions& eo) {
  const TwoViewEstimate& e = at->estimate;
  const std::optional<ModelKind> kind = e.found ? e.reported_kind() : std::nullopt;
  const ModelEstimate* m = kind ? e.model(*kind) : nullptr;
  // After a SIFT model only: a correlation model's matches are these corners' already, and
  // more of them carry more of the correlation's radial bias under strong distortion (on the
  // bundled example, λ −0.308 → −0.320 with the truth −0.300, the halves disagreeing).
  if (!m || m->inliers < 8 || e.images.size() != 2 || at->matcher != MatcherKind::Sift) return;
  // Nor after a model RANSAC was unlikely to find by a clean sample (lambda_doubt's chance
  // fit): the matches it would choose confirm it whether it is right or not, and the second
  // search costs what the first did (H-BruggeTower_separate: 10 of 176 inliers, two
  // 10,000-sample searches, the second 0.3 s and as wrong as the first).
  const SolverInfo* generator = find_solver(m->solver);
  const double p_clean = generator ? clean_sample_probability(m->inliers, static_cast<int>(e.matches.size()),
                                                              generator->sample_size, m->iterations)
                                   : 1.0;
  if (p_clean < kChanceFitBelow) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "the first model may be a chance fit (%d of %zu inliers; %d samples of %d held an outlier-free one "
                  "with probability %.2f)",
                  m->inliers, e.matches.size(), m->iterations, generator->sample_size, p_clean);
    at->guided_skipped = why;
    return;
  }
  const auto t0 = PairClock::now();
  prepare_both(fa, fb, [](const ImageFeatures& f) { f.ncc(); });
  const ImageFrame f1 = e.images[0], f2 = e.images[1];
  const double t2 = m->threshold_px * m->threshold_px;
  const Eigen::Matrix3d M = m->matrix;
  Eigen::Matrix3d Minv = Eigen::Matrix3d::Zero();
  if (*kind == ModelKind::H) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
    if (!lu.isInvertible()) return;
    Minv = lu.inverse();
  }
  const double l1 = m->lambda1, l2 = m->lambda2;
  auto admissible = [&](const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
    const Eigen::Vector2d a = f1.normalize(x1), b = f2.normalize(x2);
    const double d2 = *kind == ModelKind::H ? h_distance2(M, Minv, l1, l2, a, b, f1.scale, f2.scale)
                                            : f_distance2(M, l1, l2, a, b, f1.scale, f2.scale);
    return d2 < t2;
  };
  MotionField field;
  for (int i : m->inlier_indices) {
    field.from.push_back(e.matches[i].x1);
    field.to.push_back(e.matches[i].x2);
  }
  std::function<Eigen::Vector2d(const Eigen::Vector2d&)> predict = [&](const Eigen::Vector2d& x) { return field.predict(x); };
  if (*kind == ModelKind::H) {
    predict = [&](const Eigen::Vector2d& x) {
      Eigen::Vector2d y;
      return pixel_error_detail::transfer(M, f1.normalize(x), l1, l2, &y) ? f2.denormalize(y) : field.predict(x);
    };
  }
  const std::vector<Keypoint>& h1 = fa.harris();
  const std::vector<Keypoint>& h2 = fb.harris();
  const std::optional<NccPatches> templates =
      *kind == ModelKind::H ? h_guided_templates(fa.ncc(), h1, M, l1, l2, f1, f2) : std::nullopt;
  const std::vector<PutativeMatch> guided =
      match_ncc_guided(templates ? *templates : fa.ncc(), h1, fb.ncc(), h2, o.ncc, predict, admissible);
  PairAttempt first = *at;
  at->inliers_before_guided = first.inliers_before_guided = m->inliers;
  at->guided_matches = first.guided_matches = static_cast<int>(guided.size());
  at->estimate_before_guided_ms = first.estimate_before_guided_ms = total_ms(e.timing_ms);
  // The union: the attempt's matches and the guided ones, on one keypoint list per image
  // (the same corner matched twice, by both, is harmless: RANSAC counts it twice at most).
  if (at->matcher == MatcherKind::Ncc) {
    // The same Harris corners: keep each image-1 corner's first match.
    std::vector<char> has(h1.size(), 0);
    for (const PutativeMatch& p : at->putative) has[p.i1] = 1;
    for (const PutativeMatch& g : guided)
      if (!has[g.i1]) at->putative.push_back(g);
  } else {
    const int off1 = static_cast<int>(at->k1.size()), off2 = static_cast<int>(at->k2.size());
    at->k1.insert(at->k1.end(), h1.begin(), h1.end());
    at->k2.insert(at->k2.end(), h2.begin(), h2.end());
    for (PutativeMatch g : guided) {
      g.i1 += off1;
      g.i2 += off2;
      at->putative.push_back(g);
    }
  }
  at->match_ms += ms_since(t0);
  estimate_attempt(at, fa.image(), fb.image(), eo);
  if (!at->estimate.found) {
    *at = std::move(first);  // the first model rather than none
    return;
  }
  // The guided matches were chosen by the first model with its λ: they confirm that λ, they
  // cannot establish one, and their number would shrink σ as if they were independent (on a
  // fisheye pair λ went from not determined to +0.535 ± 0.008, the calibration says −0.394).
  // So λ stays not determined where the first estimate could not determine it, and becomes
  // so where it moved beyond the first estimate's uncertainty.
  for (auto& [k, model] : at->estimate.models) {
    LambdaCertainty& c = model.lambda_certainty;
    if (!c.determined) continue;
    const ModelEstimate* before = first.estimate.model(k);
    if (!before || !before->lambda_certainty.determined) {
      c.determined = false;
      c.reason = "not determined before guided re-matching, whose matches were chosen with that lambda";
      continue;
    }
    // The fit's own σ: both estimates assume the same distortion centre.
    const Eigen::Vector2d s = before->lambda_certainty.sigma_fit.value_or(Eigen::Vector2d::Zero());
    const double moved = std::max(std::abs(model.lambda1 - before->lambda1) - std::max(3.0 * s.x(), 0.02),
                                  std::abs(model.lambda2 - before->lambda2) - std::max(3.0 * s.y(), 0.02));
    if (moved > 0.0) {
      char why[200];
      std::snprintf(why, sizeof why, "guided re-matching moved lambda from %.3f, %.3f to %.3f, %.3f", before->lambda1,
                    before->lambda2, model.lambda1, model.lambda2);
      c.determined = false;
      c.reason = why;
    }
  }
}

}  // namespace radmatch
