#include "pipeline/lambda_checks.h"

#include "solvers/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "refine/refine.h"
#include "robust/ransac.h"
#include "solvers/registry.h"

namespace radmatch {
namespace {

// The largest fan among the inliers: the number of distinct points of one image matched to
// one point of the other (points compared on a 2-pixel grid). Many keypoints of a repetitive
// pattern can pass a ratio test onto one feature, and such a fan is a degenerate set that any
// F with its epipole there explains: a road camera's chessboard pair had 129 F "inliers", 103
// of them onto one point, and λ +0.12 ± 0.005 against a calibrated −0.087. (Tentative matches
// with several candidates per point make fans of 2 to 7, which are not; removing fans in the
// matcher instead cost accuracy on distorted real pairs.)
int largest_fan(const TwoViewData& d, const std::vector<int>& inliers) {
  using Cell = std::pair<long, long>;
  auto cell = [](const Eigen::Vector2d& x, double s) {
    return Cell(std::lround(std::floor(x.x() * s / 2.0)), std::lround(std::floor(x.y() * s / 2.0)));
  };
  int largest = 0;
  for (int side = 0; side < 2; ++side) {
    const auto& here = side == 0 ? d.x2 : d.x1;   // the shared point
    const auto& there = side == 0 ? d.x1 : d.x2;  // the points it is matched to
    const double s_here = side == 0 ? d.s2 : d.s1, s_there = side == 0 ? d.s1 : d.s2;
    std::map<Cell, std::set<Cell>> fans;
    for (int i : inliers) {
      std::set<Cell>& ends = fans[cell(here[i], s_here)];
      ends.insert(cell(there[i], s_there));
      largest = std::max(largest, static_cast<int>(ends.size()));
    }
  }
  return largest;
}

constexpr double kHalvesTolerance = 0.05;

// μ of the second radial term beyond this many of its standard deviations: the residuals show
// radial structure (lambda_certainty's misfit term).
constexpr double kMisfitSignificance = 3.0;

// The fewest inliers a half may have to be refitted and compared: twice the points that
// determine a model of the family (not the generator's sample), at least 15.
size_t min_half_of(ModelKind kind, DistortionMode mode) {
  return std::max<size_t>(15, 2 * static_cast<size_t>(minimal_solver(kind, mode).sample_size));
}

// Do the two halves of the inliers agree about λ? The covariance assumes the model is right;
// a model that fits the wrong geometry (an F across a moving object and its background, an H
// across two planes) bends λ differently in different parts of the image. Each split — left
// and right of the distortion centre in image 1, then above and below — refines the model on
// each half (each keeps the full range of radii) and compares the two λ's by the standard
// deviation of their difference, and by more than kHalvesTolerance: each half's refit is less
// well conditioned than the whole (rendered general scenes at λ = −0.3, whole-scene λ within
// 0.002: halves up to 0.037 apart, 3.6σ by the σ of before it counted one degree of freedom
// per correspondence (refine.cpp), about 1.8σ by today's; the real fisheye pairs with a wrong
// λ: halves 0.055 to 0.86 apart). A λ that cannot be cross-checked (fewer
// than min_half inliers on one side) is not determined either: its inliers cover too little of
// the image.
// Returns why the halves disagree or cannot be compared, if so.
std::optional<std::string> halves_disagree(const TwoViewModel& model, const TwoViewData& d,
                                           const std::vector<int>& inliers, ModelKind kind, DistortionMode mode,
                                           double threshold_px, const EstimateOptions& o, size_t min_half) {
  RefineOptions ro = RefineOptions::for_family(kind, mode, threshold_px, o.lambda_range, o.refinement.max_iterations);
  ro.lambda_sigma = true;
  ro.focal = essential_focal(o, d, kind);
  const int components = mode == DistortionMode::Separate ? 2 : 1;
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<int> half[2];
    for (int i : inliers) half[d.x1[i][axis] < 0.0 ? 0 : 1].push_back(i);
    if (half[0].size() < min_half || half[1].size() < min_half) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "too few inliers on one side of the centre to cross-check lambda (%s %zu and %zu, needs %zu each)",
                    axis == 0 ? "left and right" : "above and below", half[0].size(), half[1].size(), min_half);
      return std::string(why);
    }
    Eigen::Vector2d lam[2], sd[2];
    bool ok = true;
    for (int h = 0; h < 2 && ok; ++h) {
      RefineSummary rs;
      const TwoViewModel m = refine_model(model, d, half[h], ro, &rs);
      ok = rs.usable && rs.lambda_sigma && rs.lambda_sigma->allFinite();
      if (ok) {
        lam[h] = Eigen::Vector2d(m.lambda1, m.lambda2);
        sd[h] = *rs.lambda_sigma;
      }
    }
    if (!ok) continue;
    for (int k = 0; k < components; ++k) {
      if (!lambdas_disagree(lam[0][k], sd[0][k], lam[1][k], sd[1][k], kHalvesTolerance)) continue;
      const double diff = std::abs(lam[0][k] - lam[1][k]), s = std::hypot(sd[0][k], sd[1][k]);
      char why[240];
      std::snprintf(why, sizeof why,
                    "the %s halves of the inliers disagree about lambda%d: %.3f +- %.3f against %.3f +- %.3f (%.1f "
                    "standard deviations): the model does not fit the whole scene",
                    axis == 0 ? "left and right" : "upper and lower", k + 1, lam[0][k], sd[0][k], lam[1][k], sd[1][k],
                    diff / s);
      return std::string(why);
    }
  }
  return std::nullopt;
}

// The refit below starts at the shared optimum and needs few LM steps: capped at 10, the
// bench_estimate_synthetic H runs took the same instructions as uncapped (50).
constexpr int kSeparateRefitIterations = 10;

// Does one λ for both images stand for two different lenses (two cameras, or one zoom lens at
// two settings)? The shared model is refitted with λ1 and λ2 free on the same inliers; when
// they differ by more than three standard deviations of λ1 − λ2 and by more than
// kHalvesTolerance, the shared λ is a compromise between them, not a measurement of either.
// Measured on the annotated real pairs (bench_estimate_real's and radmatch pair's models):
// copies distorted by −0.1 and −0.3 refit 0.08 to 0.25 apart at 3 to 24 standard deviations
// (a zoom pair's shared λ was +0.088 ± 0.002, its refit −0.05 and −0.22); pairs of one camera
// refit at most 0.038 apart (the same zoom pair undistorted), 0.035 otherwise, though at up to
// 21 standard deviations: a real lens is not exactly a division model.
std::optional<std::string> distortions_differ(const TwoViewModel& model, const TwoViewData& d,
                                              const std::vector<int>& inliers, ModelKind kind, double threshold_px,
                                              const EstimateOptions& o) {
  RefineOptions ro = RefineOptions::for_family(kind, DistortionMode::Separate, threshold_px, o.lambda_range,
                                               std::min(o.refinement.max_iterations, kSeparateRefitIterations));
  ro.lambda_sigma = true;
  ro.focal = essential_focal(o, d, kind);
  RefineSummary rs;
  const TwoViewModel m = refine_model(model, d, inliers, ro, &rs);
  if (!rs.usable || !rs.lambda_sigma || !rs.lambda_difference_sigma) return std::nullopt;
  const double diff = std::abs(m.lambda1 - m.lambda2), s = *rs.lambda_difference_sigma;
  if (!(diff > 3.0 * s && diff > kHalvesTolerance)) return std::nullopt;
  char why[300];
  std::snprintf(why, sizeof why,
                "the two images' distortions differ: with one lambda each, %.3f +- %.3f and %.3f +- %.3f (%.1f standard "
                "deviations apart), so a shared lambda measures neither lens (use --distortion separate)",
                m.lambda1, (*rs.lambda_sigma)[0], m.lambda2, (*rs.lambda_sigma)[1], diff / s);
  return std::string(why);
}

}  // namespace

// The standard deviations of λ at a refined model (no step: the covariance at the model
// itself, with the distortion centre's part) and whether they are below
// EstimateOptions::max_lambda_sigma.
LambdaCertainty lambda_certainty(const TwoViewModel& model, const TwoViewData& d, const std::vector<int>& inliers,
                                 ModelKind kind, DistortionMode mode, double threshold_px, const EstimateOptions& o) {
  LambdaCertainty c;
  RefineOptions so = RefineOptions::for_family(kind, mode, threshold_px, o.lambda_range, 0);
  so.lambda_sigma = true;
  so.focal = essential_focal(o, d, kind);
  // How λ depends on the distortion centre, which radmatch fixes at the image centre while a
  // real lens's lies near it (a real fisheye's calibrated centre is 12 px from the image centre
  // of 640 × 640, 3.7 % of s). Where the inliers spread around the centre λ hardly depends on
  // it; on one side of the image the centre trades against λ (that fisheye's board corners in
  // two views, a pair with the board right of the centre: λ −0.458 ± 0.013 by the fit with the
  // centre at the image centre, −0.343 at the calibrated centre, −0.394 calibrated). λ's
  // linearised change for the centre of both images (one lens) moved by center_sigma along x
  // and along y (refine.h) adds in quadrature to the fit's σ. Shared λ only: with one λ per
  // image, each image's centre trades almost freely with its λ and the H or F (a rendered
  // plane at 400 × 300, λ −0.2 / −0.4, recovered within 0.005: image 1's centre moved by 4 px
  // moves λ1 by 0.057), so no separate λ would be determined.
  // Issue 37: a stereo rig's two cameras have their own principal points (EuRoC's lie (−8.3,
  // +8.9) and (+4.5, +15.7) px from the image centre): moving both centres together barely
  // changes a near-identity stereo geometry, moving them apart does, and the shared shift had
  // left λ −0.12 ± 0.005 "determined" against a calibrated −0.219. So each image's centre is
  // its own nuisance too (EstimateOptions::center_sigma_own, independent shifts in quadrature
  // with the common one) unless the user says the two images share one camera
  // (EstimateOptions::same_camera); a centre the user gave is exact.
  so.center_shift = o.center_sigma;
  so.center_shift_own = o.same_camera ? 0.0 : o.center_sigma_own;
  so.center_known = {o.centers[0].has_value(), o.centers[1].has_value()};
  // Separate λ's too, each image's λ against its own centre (what the shared shift left out:
  // it moved both λ's alike); with same_camera, the σ from before issue 37 (none for them).
  so.center_separate = !o.same_camera;
  so.radial_misfit = o.misfit_sigma;
  RefineSummary ss;
  refine_model(model, d, inliers, so, &ss);
  if (!ss.lambda_sigma) return c;
  Eigen::Vector2d sl = *ss.lambda_sigma;
  c.sigma_fit = sl;
  if (ss.lambda_center_sigma) {
    c.sigma_center = *ss.lambda_center_sigma;
    c.sigma_center_images = ss.lambda_center_sigma_images;
    sl = (sl.cwiseAbs2() + c.sigma_center->cwiseAbs2()).cwiseSqrt();
  }
  // The model's misfit of the lens: a second radial term μ r⁴ freed at the optimum
  // (refine.h, RefineSummary::radial_misfit). When the residuals hold radial structure one λ
  // cannot fit (μ beyond kMisfitSignificance of its σ), λ's move is the misfit term: the
  // whole image's λ is a compromise over the radii the inliers cover, and another set of
  // radii (other inliers, a crop, the user's undistortion) would give another.
  if (ss.radial_misfit) {
    const RefineSummary::RadialMisfit& m = *ss.radial_misfit;
    c.radial_mu = m.mu;
    c.radial_mu_sigma = m.mu_sigma;
    const bool structure = std::abs(m.mu) > kMisfitSignificance * m.mu_sigma;
    c.sigma_misfit = structure ? Eigen::Vector2d(m.lambda_move.cwiseAbs()) : Eigen::Vector2d::Zero();
    sl = (sl.cwiseAbs2() + c.sigma_misfit->cwiseAbs2()).cwiseSqrt();
  }
  c.sigma = sl;
  c.fitted = Eigen::Vector2d(model.lambda1, model.lambda2);
  c.sigma_difference = ss.lambda_difference_sigma;
  const double worst = std::max(sl.x(), sl.y());
  if (!(worst <= o.max_lambda_sigma)) {
    char why[200];  // %g prints an infinite σ as "inf"
    std::snprintf(why, sizeof why,
                  "sigma(lambda) %.3g > %.3g: the inliers do not fix the distortion (too little motion, or too small "
                  "a range of radii)",
                  worst, o.max_lambda_sigma);
    c.determined = false;
    c.reason = why;
  }
  return c;
}

std::optional<double> lambda_separation(const LambdaCertainty& c) {
  if (!c.fitted || !c.sigma_difference || !(*c.sigma_difference > 0.0) || !std::isfinite(*c.sigma_difference))
    return std::nullopt;
  return std::abs(c.fitted->x() - c.fitted->y()) / *c.sigma_difference;
}

// Reasons to doubt a λ whose σ is small: the covariance assumes the model and its inliers are
// right. Why λ is not a measurement, if it is not.
std::optional<std::string> lambda_doubt(const TwoViewModel& model, const TwoViewData& d, const std::vector<int>& inliers,
                                        ModelKind kind, DistortionMode mode, double threshold_px, int sample_size,
                                        int iterations, const EstimateOptions& o) {
  char why[240];
  // When RANSAC was unlikely ever to draw a clean sample, its model may be a chance fit of a
  // few points (an H with 16 of 148 inliers on the small chessboard of a road camera: λ = 0 ±
  // 0.013 against a calibrated −0.087).
  const int n = static_cast<int>(inliers.size());
  const double p_clean = clean_sample_probability(n, d.size(), sample_size, iterations);
  if (p_clean < kChanceFitBelow) {
    std::snprintf(why, sizeof why,
                  "the model may be a chance fit: at %.1f%% inliers, %d samples of %d held an outlier-free one with "
                  "probability %.2f",
                  100.0 * n / d.size(), iterations, sample_size, p_clean);
    return std::string(why);
  }
  // F only: an H maps one point to one point.
  const int fan = kind == ModelKind::F ? largest_fan(d, inliers) : 0;
  if (fan > 0.2 * n) {
    std::snprintf(why, sizeof why,
                  "%d of the %d inliers are matches of one point to others (a fan: a degenerate set any F explains)",
                  fan, n);
    return std::string(why);
  }
  if (auto halves = halves_disagree(model, d, inliers, kind, mode, threshold_px, o, min_half_of(kind, mode)))
    return halves;
  if (mode == DistortionMode::Shared) return distortions_differ(model, d, inliers, kind, threshold_px, o);
  return std::nullopt;
}

// F and H measure the same lens. When their distortion models' λ's differ by more than three
// standard deviations of the difference (and by more than max_difference), one of them bought
// its λ with the wrong geometry. Which one may have depends on how much of F's inliers the
// plane holds (the seed score):
// - below kDominantPlane the H is a near-planar part of a 3D scene and its λ absorbs the
//   parallax (rendered general scenes at λ = −0.3, seed scores 0.29–0.37: H −0.12 … −0.43 with
//   σ ≈ 0.012, F −0.299 ± 0.004): H's λ is in doubt;
// - from there to the selection cutoff a plane dominates and F is fixed mostly by it and a few
//   other points, while the H may span two planes or motions: both are in doubt (a fisheye
//   pair at seed score 0.77: F +0.013 ± 0.003, H −0.337 ± 0.019, calibrated −0.394);
// - at or above the cutoff H explains the scene and F is degenerate: F's λ is in doubt, and
//   only a difference beyond kDegenerateFWander is evidence against H's (rendered planes at
//   λ = −0.3: F −0.326 ± 0.004, H −0.301 ± 0.002; fisheye pairs whose H spans two motions: F
//   −0.489 ± 0.011, H 0 ± 0.018, calibrated −0.394).
// Between kDominantPlane and the cutoff an F whose λ its own checks had already refused (its σ,
// its halves) is no evidence against the H's: the disagreement is what its own checks found
// wrong with it (radmatch rank's F at 10 px on real pairs distorted by −0.1 / −0.3: a shared λ
// −0.319 ± 0.033 that the separate test could not split, against H's −0.129 / −0.313; an F
// whose halves disagree by 5.7σ, against H's −0.088 / −0.293). Below kDominantPlane the H's λ
// stays in doubt whatever F's state: a near-planar part of a 3D scene absorbs parallax.
constexpr double kDegenerateFWander = 0.05;

void check_lambda_agreement(ModelEstimate& f, ModelEstimate& h, double seed_score, double cutoff,
                            double max_difference) {
  const bool doubt_f = seed_score >= kDominantPlane;
  const LambdaCertainty &cf = f.lambda_certainty, &ch = h.lambda_certainty;
  // The fits' own σ's: the distortion centre, wherever it is, is one for both models.
  const auto &sf = cf.sigma_fit, &sh = ch.sigma_fit;
  if (!sf || !cf.fitted || !sh || !ch.fitted) return;
  for (int k = 0; k < 2; ++k) {
    if (!lambdas_disagree((*cf.fitted)[k], (*sf)[k], (*ch.fitted)[k], (*sh)[k], max_difference)) continue;
    const double diff = std::abs((*cf.fitted)[k] - (*ch.fitted)[k]), sd = std::hypot((*sf)[k], (*sh)[k]);
    char why[240];
    std::snprintf(why, sizeof why,
                  "F and H disagree about lambda%d: %.3f +- %.3f against %.3f +- %.3f (%.1f standard deviations)", k + 1,
                  (*cf.fitted)[k], (*sf)[k], (*ch.fitted)[k], (*sh)[k], diff / sd);
    const bool f_refused = !cf.determined && seed_score >= kDominantPlane && seed_score < cutoff;
    const bool doubt_h = !f_refused && (seed_score < cutoff || diff > kDegenerateFWander);
    // Likewise below the cutoff, an H whose λ its own checks refused is no evidence against
    // F's (issue 37: EuRoC stereo frames at seed scores 0.52-0.67 with the calibrated centres
    // given, F −0.231 … −0.243 against a calibrated −0.219, H's 0.004 … −0.372 with σ
    // 0.03 … 0.14 once its misfit term counts the parallax a plane cannot fit).
    const bool h_refused = !ch.determined && seed_score < cutoff;
    const bool doubt_f_here = doubt_f && !h_refused;
    for (ModelEstimate* m : {&h, &f})
      if (m->lambda_certainty.determined && (m == &h ? doubt_h : doubt_f_here)) {
        m->lambda_certainty.determined = false;
        m->lambda_certainty.reason = why;
      }
    return;
  }
}

// At or above the cutoff an H explains F's inliers (a plane, or a camera that mostly turns):
// F is degenerate there (any epipole fits) and E nearly so when the baseline is small, and its
// λ bends to whatever the degeneracy allows even when it agrees with the H's (rendered planes
// at λ = −0.3: F −0.326 ± 0.004; a real fisheye pair at seed score 0.88: E 0 ± 0.007, H 0,
// calibrated −0.394). The H's λ is the measurement there.
void doubt_degenerate_f(ModelEstimate& f, double seed_score, double cutoff, const char* name) {
  if (!f.lambda_certainty.determined || !(seed_score >= cutoff)) return;
  char why[240];
  std::snprintf(why, sizeof why,
                "seed score %.3f >= %.2f: a homography explains the %s inliers, so %s is degenerate and its lambda is "
                "not a measurement (the H's is)",
                seed_score, cutoff, name, name);
  f.lambda_certainty.determined = false;
  f.lambda_certainty.reason = why;
}

}  // namespace radmatch
