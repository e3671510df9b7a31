// match_pair (pair_pipeline.h): the matcher chosen (auto: correlation first, SIFT when it
// verifies too few matches or the coarse motion turns or scales too much), guided re-matching,
// the outcome's facts and stages; the stages themselves are pair_stages.h's.
#include "pipeline/pair_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/pair_stages.h"

namespace radmatch {

namespace {

constexpr int kMinSide = 32;  // below this there is no room for a correlation patch and its search

void check_workable(const LoadedImage& im) {
  if (im.grey.cols < kMinSide || im.grey.rows < kMinSide)
    throw InputError(im.path + ": image is " + std::to_string(im.grey.cols) + "x" + std::to_string(im.grey.rows) +
                     ", smaller than the " + std::to_string(kMinSide) + "x" + std::to_string(kMinSide) +
                     " pair needs");
}

}  // namespace

const char* matcher_name(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::Ncc: return "ncc";
    case MatcherKind::Sift: return "sift";
    case MatcherKind::Auto: return "auto";
  }
  return "?";
}

namespace {

// The front-end facts of the reported attempt, and the stages: the front end's ahead of the
// estimate's, "total" last.
PairOutcome finish_outcome(PairOutcome out, const LoadedImage& a, const LoadedImage& b, const PairOptions& o,
                           PairClock::time_point start) {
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

// One camera or two by the photos' EXIF (imaging/exif.h: make, model, serial), when the user
// said neither (--rig, --same-camera): two cameras get --rig's σ (each centre its own nuisance,
// no common part) and the report's rig record; one camera (the same serial) --same-camera's.
PairOptions with_exif_cameras(const PairOptions& o, const LoadedImage& a, const LoadedImage& b) {
  PairOptions r = o;
  EstimateOptions& e = r.estimate;
  if (e.rig || e.same_camera || !a.exif_camera || !b.exif_camera) return r;
  const std::optional<bool> two = exif_two_cameras(*a.exif_camera, *b.exif_camera);
  if (!two) return r;
  e.cameras_evidence = "EXIF: " + a.exif_camera->name() + (*two ? " and " : " in both, ") +
                       (*two ? b.exif_camera->name() : std::string("the same serial"));
  if (*two) {
    e.rig = true;
    e.center_sigma_own = e.center_sigma;
    e.center_sigma = 0.0;
  } else {
    e.same_camera = true;
  }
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
  const auto start = PairClock::now();
  const LoadedImage& a = fa.image();
  const LoadedImage& b = fb.image();
  const PairOptions o = with_exif_cameras(with_exif_focal(options, a, b), a, b);
  check_workable(a);
  check_workable(b);
  check_given_center(a.path, a.grey.cols, a.grey.rows, o.estimate, 1);
  check_given_center(b.path, b.grey.cols, b.grey.rows, o.estimate, 2);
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
    const auto t_coarse = PairClock::now();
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
    const auto t_coarse = PairClock::now();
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
  const auto start = PairClock::now();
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
