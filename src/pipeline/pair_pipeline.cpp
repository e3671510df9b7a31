#include "pipeline/pair_pipeline.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>

#include "geometry/pixel_error.h"
#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/lambda_checks.h"
#include "robust/ransac.h"
#include "solvers/registry.h"

namespace radmatch {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr int kMinSide = 32;  // below this there is no room for a correlation patch and its search

// The robust estimation on an attempt's putative matches (replacing any earlier estimate).
void estimate_attempt(PairAttempt* at, const LoadedImage& a, const LoadedImage& b, const EstimateOptions& eo) {
  at->estimate = estimate_two_view(estimate_input(*at, image_info_for(a), image_info_for(b)), eo);
}

// Both images' features in parallel (a no-op for those already computed); the milliseconds.
template <class Prepare>
double prepare_both(const ImageFeatures& fa, const ImageFeatures& fb, Prepare&& prepare) {
  const auto t0 = Clock::now();
  std::exception_ptr failure;
  std::thread other([&] {
    try {
      prepare(fb);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  try {
    prepare(fa);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failure) std::rethrow_exception(failure);
  return ms_since(t0);
}

// The coarse-to-fine search's motion (PairOptions::coarse_to_fine), when it applies.
std::optional<CoarseMotion> coarse_motion_of(const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o) {
  if (!o.coarse_to_fine || o.ncc.motion) return std::nullopt;
  prepare_both(fa, fb, [](const ImageFeatures& f) { f.coarse(); });
  return estimate_coarse_motion(fa.coarse(), fb.coarse(), o.coarse);
}

PairAttempt run_attempt(MatcherKind kind, const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o,
                        const EstimateOptions& eo, const std::optional<CoarseMotion>& coarse = std::nullopt) {
  PairAttempt at;
  at.matcher = kind;
  const LoadedImage& a = fa.image();
  const LoadedImage& b = fb.image();
  auto prepare = [&](auto&& f) { return prepare_both(fa, fb, f); };
  if (kind == MatcherKind::Ncc) {
    at.detect_ms = prepare([](const ImageFeatures& f) { f.ncc(); });
    const auto t0 = Clock::now();
    at.k1 = fa.harris();
    at.k2 = fb.harris();
    NccOptions ncc = o.ncc;
    if (coarse && coarse->found) ncc.motion = coarse->field;
    const Eigen::Matrix2d warp = coarse ? coarse->patch_warp() : Eigen::Matrix2d::Identity();
    if (warp.isIdentity(0.0)) {
      at.putative = match_ncc_prepared(fa.ncc(), at.k1, fb.ncc(), at.k2, ncc);
    } else {
      // Image 2 turned or scaled: its patches on the similarity's grid.
      at.putative = match_ncc_prepared(fa.ncc(), at.k1, warp_ncc_patches(fb.ncc(), at.k2, warp), at.k2, ncc);
    }
    at.match_ms = ms_since(t0);
  } else {
    at.detect_ms = prepare([](const ImageFeatures& f) { f.sift(); });
    const auto t0 = Clock::now();
    at.k1 = fa.sift().kps;
    at.k2 = fb.sift().kps;
    at.putative = match_sift_features(fa.sift(), fb.sift(), o.sift);
    at.match_ms = ms_since(t0);
  }
  at.raw_putative = static_cast<int>(at.putative.size());
  if (o.consensus_filter && kind == MatcherKind::Ncc) {
    const auto t0 = Clock::now();
    at.putative = filter_by_motion_consensus(at.putative, at.k1, at.k2, a.grey.cols, a.grey.rows, o.consensus);
    at.match_ms += ms_since(t0);
  }
  estimate_attempt(&at, a, b, eo);
  return at;
}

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

// PairOptions::guided, on an attempt with a model.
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
  const auto t0 = Clock::now();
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

void check_workable(const LoadedImage& im) {
  if (im.grey.cols < kMinSide || im.grey.rows < kMinSide)
    throw InputError(im.path + ": image is " + std::to_string(im.grey.cols) + "x" + std::to_string(im.grey.rows) +
                     ", smaller than the " + std::to_string(kMinSide) + "x" + std::to_string(kMinSide) +
                     " pair needs");
}

}  // namespace

EstimateInput estimate_input(const PairAttempt& at, const ImageInfo& a, const ImageInfo& b) {
  EstimateInput in;
  in.image1 = a;
  in.image2 = b;
  in.x1.reserve(at.putative.size());
  in.x2.reserve(at.putative.size());
  in.scores.reserve(at.putative.size());
  for (const auto& m : at.putative) {
    in.x1.push_back(at.k1[m.i1].px);
    in.x2.push_back(at.k2[m.i2].px + Eigen::Vector2d(m.dx2, m.dy2));
    in.scores.push_back(m.score);  // NCC, or 1 − SIFT's distance ratio: PROSAC's order
  }
  return in;
}

const char* matcher_name(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::Ncc: return "ncc";
    case MatcherKind::Sift: return "sift";
    case MatcherKind::Auto: return "auto";
  }
  return "?";
}

ImageInfo image_info_for(const LoadedImage& image) {
  ImageInfo i;
  static_cast<ImageFrame&>(i) = ImageFrame::for_image(image.grey.cols, image.grey.rows);
  i.path = image.path;
  return i;
}

int PairAttempt::verified() const {
  const ModelEstimate* m = estimate.found ? estimate.reported_model() : nullptr;
  return m ? m->inliers : 0;
}

double PairAttempt::coverage() const {
  const ModelEstimate* m = estimate.found ? estimate.reported_model() : nullptr;
  if (!m || k1.empty() || estimate.images.empty()) return 0.0;
  const ImageInfo& im = estimate.images[0];
  constexpr int kCells = 8;
  auto cell = [&](const Eigen::Vector2d& p) {
    const int cx = std::clamp(static_cast<int>(p.x() * kCells / im.width), 0, kCells - 1);
    const int cy = std::clamp(static_cast<int>(p.y() * kCells / im.height), 0, kCells - 1);
    return cy * kCells + cx;
  };
  std::vector<char> has_kp(kCells * kCells, 0), has_inlier(kCells * kCells, 0);
  for (const auto& k : k1) has_kp[cell(k.px)] = 1;
  for (int i : m->inlier_indices) has_inlier[cell(estimate.matches[i].x1)] = 1;
  int a = 0, b = 0;
  for (int c = 0; c < kCells * kCells; ++c) {
    a += has_inlier[c] && has_kp[c];
    b += has_kp[c];
  }
  return b ? static_cast<double>(a) / b : 0.0;
}

ImageFeatures::ImageFeatures(LoadedImage image, const PairOptions& o, const FeatureDiskCache* disk_cache)
    : image_(std::move(image)),
      harris_options_(o.harris),
      coarse_options_(o.coarse),
      patch_radius_(o.ncc.patch_radius),
      sift_options_(o.sift),
      disk_cache_(disk_cache) {}

const std::vector<Keypoint>& ImageFeatures::harris() const {
  std::call_once(harris_once_, [&] {
    const auto t0 = Clock::now();
    auto cached = disk_cache_ ? disk_cache_->load_harris(image_.grey, harris_options_) : std::nullopt;
    if (cached) {
      harris_ = std::move(*cached);
    } else {
      harris_ = detect_harris(image_.grey, harris_options_);
      if (disk_cache_) disk_cache_->store_harris(image_.grey, harris_options_, harris_);
    }
    account(t0, cached.has_value());
  });
  return harris_;
}

const NccPatches& ImageFeatures::ncc() const {
  const std::vector<Keypoint>& k = harris();
  std::call_once(ncc_once_, [&] {
    const auto t0 = Clock::now();
    ncc_ = prepare_ncc(image_.grey, k, patch_radius_);
    account(t0, false);
  });
  return ncc_;
}

const CoarseLevel& ImageFeatures::coarse() const {
  std::call_once(coarse_once_, [&] {
    const auto t0 = Clock::now();
    coarse_ = prepare_coarse(image_.grey, coarse_options_);
    account(t0, false);
  });
  return coarse_;
}

const SiftFeatures& ImageFeatures::sift() const {
  std::call_once(sift_once_, [&] {
    const auto t0 = Clock::now();
    auto cached = disk_cache_ ? disk_cache_->load_sift(image_.grey, sift_options_) : std::nullopt;
    if (cached) {
      sift_ = std::move(*cached);
    } else {
      sift_ = describe_sift(image_.grey, sift_options_);
      if (disk_cache_) disk_cache_->store_sift(image_.grey, sift_options_, sift_);
    }
    account(t0, cached.has_value());
  });
  return sift_;
}

void ImageFeatures::account(std::chrono::steady_clock::time_point since, bool disk_hit) const {
  std::lock_guard lock(ms_mutex_);
  ms_ += ms_since(since);
  disk_hits_ += disk_hit;
}

int ImageFeatures::disk_hits() const {
  std::lock_guard lock(ms_mutex_);
  return disk_hits_;
}

double ImageFeatures::detect_ms() const {
  std::lock_guard lock(ms_mutex_);
  return ms_;
}

namespace {

// The front-end facts of the reported attempt, and the stages: the front end's ahead of the
// estimate's, "total" last.
PairOutcome finish_outcome(PairOutcome out, const LoadedImage& a, const LoadedImage& b, const PairOptions& o,
                           Clock::time_point start) {
  const PairAttempt& r = out.result;
  out.matcher_requested = o.matcher;
  out.exif_orientation = {a.exif_orientation, b.exif_orientation};
  out.exif_focal_35mm = {a.focal_35mm, b.focal_35mm};
  out.source_depth_bits = {a.source_depth_bits, b.source_depth_bits};
  if (r.matcher == MatcherKind::Ncc) {
    const int ww = o.ncc.window_width > 0 ? o.ncc.window_width : default_ncc_window(a.grey.cols, a.grey.rows);
    out.ncc_window = std::array<int, 2>{ww, o.ncc.window_height > 0 ? o.ncc.window_height : ww};
  }
  StageTimes timing;
  for (const auto& at : out.abandoned) {
    std::string p = matcher_name(at.matcher);
    p.append("_attempt_");
    timing.emplace_back(p + "detect", at.detect_ms);
    timing.emplace_back(p + "match", at.match_ms);
    timing.emplace_back(p + "estimate", total_ms(at.estimate.timing_ms));
  }
  timing.emplace_back("detect", r.detect_ms);
  timing.emplace_back("match", r.match_ms);
  if (r.guided_matches >= 0) timing.emplace_back("estimate_before_guided", r.estimate_before_guided_ms);
  for (const auto& st : r.estimate.timing_ms)
    if (st.first != "total") timing.push_back(st);
  timing.emplace_back("total", ms_since(start));
  out.timing_ms = std::move(timing);
  return out;
}

// PairOptions::exif_focal: the focal lengths from both images' EXIF, unless some were given.
PairOptions with_exif_focal(const PairOptions& o, const LoadedImage& a, const LoadedImage& b) {
  PairOptions r = o;
  if (!o.exif_focal || o.estimate.focal1_px || o.estimate.focal2_px || !a.focal_35mm || !b.focal_35mm) return r;
  r.estimate.focal1_px = focal_px_from_35mm(*a.focal_35mm, a.grey.cols, a.grey.rows);
  r.estimate.focal2_px = focal_px_from_35mm(*b.focal_35mm, b.grey.cols, b.grey.rows);
  r.estimate.focal_source = "exif_35mm";
  return r;
}

}  // namespace

void PairOptions::check() const {
  if (harris.max_points < 1) throw OptionError("max_points", "must be at least 1");
  if (!(ncc.threshold >= -1.0f && ncc.threshold <= 1.0f)) throw OptionError("ncc_threshold", "must be in [-1, 1]");
  if (ncc.patch_radius < 1) throw OptionError("patch_radius", "must be at least 1");
  if (ncc.window_width < 0 || ncc.window_height < 0) throw OptionError("window", "must be positive");
  if (ncc.max_candidates < 1) throw OptionError("candidates", "must be at least 1");
  if (!(sift.ratio > 0.0 && sift.ratio <= 1.0)) throw OptionError("ratio", "must be in (0, 1]");
  if (sift.max_features < 0) throw OptionError("max_features", "must not be negative");
  if (min_verified < 0) throw OptionError("min_verified", "must not be negative");
  if (!(min_verified_share >= 0.0 && min_verified_share <= 1.0) || !(min_coverage >= 0.0 && min_coverage <= 1.0))
    throw OptionError("min_verified", "shares must be in [0, 1]");
  if (ncc_attempt_max_iterations < 1) throw OptionError("max_iterations", "must be at least 1");
  if (coarse.max_side < 32 || coarse.max_points < 4 || coarse.min_anchors < 4)
    throw OptionError("coarse", "the coarse level needs at least 32 px, 4 corners and 4 anchors");
  if (!(ncc_max_rotation_deg >= 0.0) || !(ncc_max_scale_change >= 1.0))
    throw OptionError("coarse", "rotation limit must be ≥ 0 and scale limit ≥ 1");
  estimate.check();
}

PairOutcome match_pair(const LoadedImage& a, const LoadedImage& b, const PairOptions& o) {
  const ImageFeatures fa(a, o), fb(b, o);
  return match_pair(fa, fb, o);
}

PairOutcome match_pair(const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& options) {
  options.check();
  const auto start = Clock::now();
  const LoadedImage& a = fa.image();
  const LoadedImage& b = fb.image();
  const PairOptions o = with_exif_focal(options, a, b);
  check_workable(a);
  check_workable(b);
  if (a.grey.size() == b.grey.size() && cv::norm(a.grey, b.grey, cv::NORM_INF) == 0.0)
    throw InputError(a.path + " and " + b.path + ": the two images are identical, there is no motion to estimate");

  PairOutcome out;
  if (o.matcher == MatcherKind::Auto) {
    // The correlation matches are judged at thresholds no looser than the defaults: with a
    // loose F threshold (radmatch rank's 10-20 px) a wrong epipolar geometry takes in enough
    // wrong matches to pass, and SIFT would never get its turn.
    // With fewer putative matches than min_verified the attempt cannot pass: it is not
    // estimated. Separate distortion is verified with the shared-λ model (f9l, some 20 times
    // faster than f9l1l2); an accepted attempt is then estimated as asked.
    const EstimateOptions defaults;
    EstimateOptions trial = o.estimate;
    trial.ransac.max_iterations = std::min(trial.ransac.max_iterations, o.ncc_attempt_max_iterations);
    trial.threshold.f_px = std::min(trial.threshold.f_px, defaults.threshold.f_px);
    trial.threshold.h_px = std::min(trial.threshold.h_px, defaults.threshold.h_px);
    trial.min_correspondences = std::max(trial.min_correspondences, o.min_verified);
    trial.ransac.f_min_inliers_of_interest = std::max(trial.ransac.f_min_inliers_of_interest, o.min_verified);
    const DistortionMode asked = o.estimate.distortion.value_or(default_distortion(image_info_for(a), image_info_for(b)));
    if (asked == DistortionMode::Separate && o.estimate.solver.empty()) trial.distortion = DistortionMode::Shared;
    const auto t_coarse = Clock::now();
    const std::optional<CoarseMotion> coarse = coarse_motion_of(fa, fb, o);
    const double coarse_ms = ms_since(t_coarse);
    out.coarse_motion = coarse;
    if (coarse && coarse->found &&
        (std::abs(coarse->rotation_deg) > o.ncc_max_rotation_deg || coarse->scale > o.ncc_max_scale_change ||
         coarse->scale < 1.0 / o.ncc_max_scale_change)) {
      char why[300];
      std::snprintf(why, sizeof why,
                    "ncc not tried: the coarse motion turns the image by %.0f deg and scales it by %.2f (corners are "
                    "detected at one scale; limits %.0f deg, %.2f): sift",
                    coarse->rotation_deg, coarse->scale, o.ncc_max_rotation_deg, o.ncc_max_scale_change);
      out.fallback_reason = why;
      out.result = run_attempt(MatcherKind::Sift, fa, fb, o, o.estimate);
      out.result.detect_ms += coarse_ms;
      if (o.guided) guided_rematch(&out.result, fa, fb, o, o.estimate);
      return finish_outcome(std::move(out), a, b, o, start);
    }
    PairAttempt ncc = run_attempt(MatcherKind::Ncc, fa, fb, o, trial, coarse);
    ncc.detect_ms += coarse_ms;
    const int v = ncc.verified();
    const double share = ncc.putative.empty() ? 0.0 : static_cast<double>(v) / ncc.putative.size();
    const double cover = ncc.coverage();
    if (v >= o.min_verified && share >= o.min_verified_share && cover >= o.min_coverage) {
      if (trial.threshold.f_px != o.estimate.threshold.f_px || trial.threshold.h_px != o.estimate.threshold.h_px ||
          trial.distortion != o.estimate.distortion)
        estimate_attempt(&ncc, a, b, o.estimate);  // the verified matches, estimated as asked
      out.result = std::move(ncc);
    } else {
      char why[300];
      std::snprintf(why, sizeof why,
                    "ncc verified %d of %zu putative matches covering %.0f%% of the image (needs %d, %.0f%% of the "
                    "putative matches and %.0f%% coverage): fell back to sift",
                    v, ncc.putative.size(), 100 * cover, o.min_verified, 100 * o.min_verified_share, 100 * o.min_coverage);
      out.fallback_reason = why;
      out.abandoned.push_back(std::move(ncc));
      out.result = run_attempt(MatcherKind::Sift, fa, fb, o, o.estimate);
    }
  } else {
    const auto t_coarse = Clock::now();
    const std::optional<CoarseMotion> coarse =
        o.matcher == MatcherKind::Ncc ? coarse_motion_of(fa, fb, o) : std::optional<CoarseMotion>();
    const double coarse_ms = ms_since(t_coarse);
    out.coarse_motion = coarse;
    out.result = run_attempt(o.matcher, fa, fb, o, o.estimate, coarse);
    out.result.detect_ms += coarse_ms;
  }
  if (o.guided) guided_rematch(&out.result, fa, fb, o, o.estimate);
  return finish_outcome(std::move(out), a, b, o, start);
}

PairOutcome match_pair_files(const std::string& path1, const std::string& path2, const PairOptions& o,
                             LoadedImage* image1, LoadedImage* image2) {
  o.check();
  const auto start = Clock::now();
  if (same_file(path1, path2))
    throw InputError(path1 + " and " + path2 + ": the same file twice, there is no motion to estimate");
  LoadedImage a, b;
  std::exception_ptr failure2;
  std::thread other([&] {
    try {
      b = load_image(path2);
    } catch (...) {
      failure2 = std::current_exception();
    }
  });
  try {
    a = load_image(path1);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failure2) std::rethrow_exception(failure2);
  const double decode_ms = ms_since(start);
  PairOutcome out = match_pair(a, b, o);
  auto& t = out.timing_ms;
  t.insert(t.begin(), {"decode", decode_ms});
  t.back().second = ms_since(start);
  if (image1) *image1 = std::move(a);
  if (image2) *image2 = std::move(b);
  return out;
}

}  // namespace radmatch
