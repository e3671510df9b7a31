#include "pipeline/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <sstream>

#include "geometry/rotation.h"
#include "imaging/camera_calibration.h"
#include "imaging/exif.h"
#include "io/errors.h"
#include "pipeline/calibrate_init.h"
#include "pipeline/calibrate_pooled.h"
#include "pipeline/number_text.h"
#include "refine/bundle_adjustment.h"

namespace radmatch {

void CalibrateOptions::check() const {
  frames.check();
  pair.check();
  if (focal_px && !(std::isfinite(*focal_px) && *focal_px > 0)) throw OptionError("focal", "must be finite and positive");
  if (centre_px && !centre_px->allFinite()) throw OptionError("center", "must be finite");
  if (!(std::isfinite(centre_sigma) && centre_sigma >= 0)) throw OptionError("center_sigma", "must be 0 or more");
  if (!(std::isfinite(max_lambda_sigma) && max_lambda_sigma > 0))
    throw OptionError("max_lambda_sigma", "must be finite and positive");
  if (link_gap < 1 || link_gap > 5) throw OptionError("link_gap", "must be 1 to 5");
  if (min_track_views < 3) throw OptionError("min_track_views", "must be at least 3");
  if (window_views < 3) throw OptionError("window", "must be at least 3 views");
  if (!(std::isfinite(outlier_px) && outlier_px > 0)) throw OptionError("threshold", "must be finite and positive");
}

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// The tracks' observations in views [first, first + count), renumbered from 0; those with at
// least min_views of them.
std::vector<Track> window_tracks(const std::vector<Track>& tracks, int first, int count, int min_views) {
  std::vector<Track> out;
  for (const auto& t : tracks) {
    Track w;
    for (const auto& o : t.observations)
      if (o.view >= first && o.view < first + count) w.observations.push_back({o.view - first, o.x});
    if (static_cast<int>(w.observations.size()) >= min_views) out.push_back(std::move(w));
  }
  return out;
}

// The state seen from view r: its pose becomes the identity and view s's translation unit length.
BundleState rebased(const BundleState& state, int r, int s) {
  BundleState out = state;
  const Eigen::Matrix3d R0 = rotation_of(state.poses[r].rotation);
  const Eigen::Vector3d t0 = state.poses[r].translation;
  for (auto& X : out.points) X = R0 * X + t0;
  for (auto& pose : out.poses) {
    const Eigen::Matrix3d R = rotation_of(pose.rotation) * R0.transpose();
    pose.translation = pose.translation - R * t0;
    pose.rotation = angle_axis_of(R);
  }
  const double k = out.poses[s].translation.norm();
  if (k > 1e-12) {
    for (auto& X : out.points) X /= k;
    for (auto& pose : out.poses) pose.translation /= k;
  }
  return out;
}

BundleOptions bundle_options(const CalibrateOptions& o, const ImageFrame& frame, bool covariance) {
  BundleOptions b;
  b.scale_px = frame.scale;
  b.loss_px = 1.0;
  b.fit_centre = o.fit_centre;
  b.centre_sigma = o.fit_centre ? 0.0 : o.centre_sigma;
  b.lambda_min = o.lambda_min;
  b.lambda_max = o.lambda_max;
  b.covariance = covariance;
  return b;
}

// The rotation-only model is chosen when it explains at least this share of the observations the
// general model explains within outlier_px.
constexpr double kRotationShare = 0.97;

struct WindowFit {
  bool ok = false;
  std::string failure;
  InitialReconstruction rec;
  std::vector<BundleObservation> observations;
  BundleResult ba;
};

// One window: the best of the starts by the observations it explains within outlier_px, then
// the adjustment once more on those with the covariance.
WindowFit fit_window(const std::vector<Track>& tracks, int n_views, const ImageFrame& frame,
                     const std::vector<std::pair<double, double>>& starts, const CalibrateOptions& o) {
  // Each start on its own (in parallel, two at a time): its reconstruction and adjustment.
  struct Tried {
    std::optional<InitialReconstruction> rec;
    BundleResult ba;
    std::vector<BundleObservation> within;
    std::string failure;
  };
  const auto attempt = [&](double lambda0, double focal0, bool rotation) {
    Tried t;
    BundleOptions b = bundle_options(o, frame, false);
    t.rec = rotation ? initial_rotations(tracks, n_views, frame, lambda0, focal0, &t.failure)
                     : initial_reconstruction(tracks, n_views, frame, lambda0, focal0, b, &t.failure);
    if (!t.rec) return t;
    b.fixed_view = t.rec->fixed_view;
    b.scale_view = t.rec->scale_view;
    b.rotation_only = rotation;
    t.ba = bundle_adjust(t.rec->observations, t.rec->state, b);
    if (!t.ba.usable) {
      t.failure = "the adjustment did not converge";
      t.rec.reset();
      return t;
    }
    t.within = observations_within(tracks, *t.rec, t.ba.state, frame, o.outlier_px);
    return t;
  };
  // The starts of the general model, then of a camera that only turns (its translations zero,
  // its points directions: the H case, which fixes λ where the general model has a whole family
  // of nearly equal solutions; on rendered turning sequences the general adjustment ended at
  // λ ≈ 0 with twice the focal length and a σ of 0.02).
  std::vector<std::pair<std::pair<double, double>, bool>> jobs;
  for (const auto& s0 : starts) jobs.push_back({s0, false});
  for (const auto& s0 : starts) jobs.push_back({s0, true});
  std::vector<Tried> tried(jobs.size());
  for (size_t i = 0; i < jobs.size(); i += 2) {
    auto second = i + 1 < jobs.size() ? std::async(std::launch::async, attempt, jobs[i + 1].first.first,
                                                   jobs[i + 1].first.second, jobs[i + 1].second)
                                      : std::future<Tried>();
    tried[i] = attempt(jobs[i].first.first, jobs[i].first.second, jobs[i].second);
    if (second.valid()) tried[i + 1] = second.get();
  }
  // The best of each model: the most observations explained within outlier_px, then the lower
  // cost. The rotation model wins when it explains at least kRotationShare of what the general
  // one does: with fewer parameters it is the one the data support.
  const auto best_of = [&](bool rotation) {
    int best = -1;
    for (size_t i = 0; i < tried.size(); ++i) {
      if (jobs[i].second != rotation || !tried[i].rec) continue;
      if (best < 0 || tried[i].within.size() > tried[best].within.size() ||
          (tried[i].within.size() == tried[best].within.size() && tried[i].ba.final_cost < tried[best].ba.final_cost))
        best = static_cast<int>(i);
    }
    return best;
  };
  const int general = best_of(false), rotation = best_of(true);
  int chosen = general;
  if (rotation >= 0 &&
      (general < 0 || tried[rotation].within.size() >= kRotationShare * tried[general].within.size()))
    chosen = rotation;
  WindowFit best;
  std::string failure = "no start";
  for (const auto& t : tried)
    if (!t.rec) failure = t.failure;
  if (chosen >= 0) {
    best.rec = std::move(*tried[chosen].rec);
    best.ba = std::move(tried[chosen].ba);
    best.observations = std::move(tried[chosen].within);
    best.ok = true;
  }
  if (!best.ok) {
    best.failure = failure;
    return best;
  }
  // The gauge on views that stayed in: the first holds its pose, the last its distance.
  int first = static_cast<int>(best.rec.placed.size()), last = -1;
  for (const auto& ob : best.observations) first = std::min(first, ob.view), last = std::max(last, ob.view);
  if (last <= first) {
    best.ok = false;
    best.failure = "too few views keep enough observations";
    return best;
  }
  BundleOptions b = bundle_options(o, frame, true);
  b.fixed_view = first;
  b.scale_view = best.rec.rotation_only ? first : last;
  b.rotation_only = best.rec.rotation_only;
  best.ba = bundle_adjust(best.observations, rebased(best.ba.state, first, b.scale_view), b);
  best.ok = best.ba.usable;
  if (!best.ok) best.failure = "the adjustment did not converge";
  return best;
}

// λ of the views [from, to) of a fitted window alone: the observations of those views, the
// state rebased on the first placed one. None when too few views or observations remain.
std::optional<BundleResult> refit_views(const WindowFit& fit, int from, int to, const ImageFrame& frame,
                                        const CalibrateOptions& o) {
  std::vector<int> placed;
  for (int v = from; v < to; ++v)
    if (fit.rec.placed[v]) placed.push_back(v);
  if (placed.size() < 3) return std::nullopt;
  std::vector<BundleObservation> obs;
  for (const auto& ob : fit.observations)
    if (ob.view >= from && ob.view < to) obs.push_back(ob);
  obs = well_constrained(std::move(obs), fit.rec.state.points.size(), fit.rec.state.poses.size());
  if (obs.size() < 50) return std::nullopt;
  BundleOptions b = bundle_options(o, frame, true);
  b.fixed_view = placed.front();
  b.scale_view = fit.rec.rotation_only ? placed.front() : placed.back();
  b.rotation_only = fit.rec.rotation_only;
  BundleResult r = bundle_adjust(obs, rebased(fit.ba.state, placed.front(), placed.back()), b);
  if (!r.usable) return std::nullopt;
  return r;
}

// The starts of the first window: λ0 = −0.15 (between none and a strong barrel) and focal lengths
// f0 (normalised, f_px / s) from long to wide, or the known one with two λ0's. On the GoPro
// frames any of several starts reaches the same optimum (λ −0.358 … −0.366, f 378–380 px), but
// a start may also end in a drifted chain of views (a third to a sixth of the observations);
// the best of four explains the most.
std::vector<std::pair<double, double>> start_grid(const std::optional<double>& focal_px, double scale) {
  if (focal_px) return {{-0.15, *focal_px / scale}, {-0.4, *focal_px / scale}};
  return {{-0.15, 0.5}, {-0.15, 0.8}, {-0.15, 1.1}, {-0.15, 1.5}};
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Inverse-variance mean of estimates with σ's; its σ and the weighted standard error of the
// spread (K ≥ 2).
struct Pooled {
  double value = 0.0, sigma = 0.0, spread = 0.0;
};
Pooled pool(const std::vector<std::pair<double, double>>& estimates) {
  Pooled p;
  double sw = 0.0, swx = 0.0;
  for (const auto& [x, s] : estimates) {
    const double w = 1.0 / std::max(s * s, 1e-12);
    sw += w;
    swx += w * x;
  }
  p.value = swx / sw;
  p.sigma = std::sqrt(1.0 / sw);
  if (estimates.size() >= 2) {
    double ss = 0.0;
    for (const auto& [x, s] : estimates) ss += (x - p.value) * (x - p.value) / std::max(s * s, 1e-12);
    p.spread = std::sqrt(ss / ((estimates.size() - 1) * sw));
  }
  return p;
}

// The reported model's inliers of a verified pair, in pixels: one pair of the pooled fallback.
std::optional<PooledPairInput> pooled_pair(const PairOutcome& outcome, int view_a, int view_b) {
  const PairAttempt& at = outcome.result;
  const auto kind = at.estimate.found ? at.estimate.reported_kind() : std::nullopt;
  const ModelEstimate* model = kind ? at.estimate.model(*kind) : nullptr;
  if (!model) return std::nullopt;
  PooledPairInput p{view_a, view_b, {}, {}, *kind};
  p.choose_kind = true;  // calibrate's pairs estimate F alone
  for (int i : model->inlier_indices) {
    const PutativeMatch& m = at.putative[i];
    p.x1.push_back(at.k1[m.i1].px);
    p.x2.push_back(at.k2[m.i2].px);
  }
  return p;
}

// The verified matches of a pair (its reported attempt's, and those of a correlation attempt that
// SIFT replaced: its corners continue the tracks of the pairs before and after) into the tracks;
// the reported attempt's count.
int add_verified_matches(const PairOutcome& outcome, int view_a, int view_b, TrackBuilder* builder) {
  int verified = 0;
  std::vector<const PairAttempt*> attempts = {&outcome.result};
  for (const auto& a : outcome.abandoned) attempts.push_back(&a);
  for (const PairAttempt* at : attempts) {
    const ModelEstimate* model = at->estimate.found ? at->estimate.reported_model() : nullptr;
    if (!model) continue;
    // The keypoints themselves (not NCC's sub-pixel shift of image 2's, which aligns it to the
    // other view's corner): one position per corner and view, whichever pair saw it.
    const int64_t detector = at->matcher == MatcherKind::Sift ? int64_t{1} << 32 : 0;
    std::vector<Eigen::Vector2d> xa, xb;
    std::vector<int64_t> ka, kb;
    for (int i : model->inlier_indices) {
      const PutativeMatch& m = at->putative[i];
      xa.push_back(at->k1[m.i1].px);
      xb.push_back(at->k2[m.i2].px);
      ka.push_back(detector + m.i1);
      kb.push_back(detector + m.i2);
    }
    builder->add_matches(view_a, view_b, xa, xb, ka, kb);
    if (at == &outcome.result) verified = static_cast<int>(xa.size());
  }
  return verified;
}

}  // namespace

void calibrate_from_tracks(const std::vector<Track>& tracks, int n_views, std::optional<double> focal_guess,
                           const CalibrateOptions& o, CalibrateResult* result) {
  CalibrateResult& r = *result;
  const ImageFrame& frame = r.frame;
  const auto t0 = Clock::now();
  r.tracks = static_cast<int>(tracks.size());
  if (static_cast<int>(r.views.size()) < n_views) r.views.resize(n_views);

  std::vector<double> motion;
  for (const auto& t : tracks) {
    double m = 0.0;
    for (const auto& ob : t.observations) m = std::max(m, (ob.x - t.observations.front().x).norm());
    motion.push_back(m);
  }
  r.median_motion_px = median(motion);
  r.centre_fitted = o.fit_centre;
  if (tracks.empty() || r.median_motion_px < o.min_motion_px) {
    r.failure = tracks.empty() ? "no point was tracked over " + std::to_string(o.min_track_views) + " views"
                               : "the camera does not move: the tracks' median motion is " +
                                     fixed_text(r.median_motion_px, 2) + " px";
    r.reason = r.failure;
    return;
  }

  // Windows of consecutive views. A window ends early where its views stop being placed (the
  // tracks broke: a cut, a blur, a matcher that changed detector): the next starts there.
  std::vector<WindowFit> fits;
  std::vector<std::pair<double, double>> window_lambdas;  // (λ, σ) of the windows that gave one
  std::optional<std::pair<double, double>> previous;
  for (int first = 0; first + 3 <= n_views;) {
    int count = std::min(o.window_views, n_views - first);
    if (n_views - first - count < 3) count = n_views - first;  // no tail too short to adjust
    const auto wt = window_tracks(tracks, first, count, o.min_track_views);
    std::vector<std::pair<double, double>> starts;
    if (previous) starts.push_back(*previous);
    else starts = start_grid(focal_guess, frame.scale);
    WindowFit fit = fit_window(wt, count, frame, starts, o);
    if (!fit.ok && previous) fit = fit_window(wt, count, frame, start_grid(focal_guess, frame.scale), o);
    CalibrateWindow cw;
    cw.first_view = first;
    cw.tracks = static_cast<int>(wt.size());
    int advance = count;
    if (fit.ok) {
      int last_placed = 0;
      for (int v = 0; v < count; ++v)
        if (fit.rec.placed[v]) last_placed = v;
      advance = std::max(3, last_placed + 1);
      cw.placed = static_cast<int>(std::count(fit.rec.placed.begin(), fit.rec.placed.end(), true));
      cw.observations = static_cast<int>(fit.observations.size());
      for (const auto& t : wt)
        for (const auto& ob : t.observations) cw.track_observations += ob.view < advance;
      cw.lambda = fit.ba.state.lambda;
      cw.focal = fit.ba.state.focal;
      cw.rms_px = fit.ba.residual_sigma_px;
      cw.lambda_sigma = fit.ba.lambda_sigma;
      cw.rotation_only = fit.rec.rotation_only;
      previous = std::make_pair(fit.ba.state.lambda, fit.ba.state.focal);
      if (fit.ba.lambda_sigma) window_lambdas.emplace_back(fit.ba.state.lambda, *fit.ba.lambda_sigma);
      // Per-view residuals.
      std::vector<double> sum2(count, 0.0);
      std::vector<int> n(count, 0);
      for (size_t i = 0; i < fit.observations.size(); ++i) {
        const int v = fit.observations[i].view;
        sum2[v] += fit.ba.residual_px[i] * fit.ba.residual_px[i];
        ++n[v];
      }
      for (int v = 0; v < count; ++v) {
        auto& view = r.views[first + v];
        view.used = fit.rec.placed[v] && n[v] > 0;
        view.observations = n[v];
        view.rms_px = n[v] ? std::sqrt(sum2[v] / n[v]) : 0.0;
      }
      r.observations += cw.observations;
      r.track_observations += cw.track_observations;
    } else {
      cw.failure = fit.failure;
    }
    cw.views = std::min(advance, count);
    r.windows.push_back(cw);
    fits.push_back(std::move(fit));
    first += advance;
    if (o.progress) o.progress("adjust", first, n_views);
  }
  r.timing_ms.emplace_back("adjust", ms_since(t0));

  // The estimate: the one window, or the windows pooled.
  const WindowFit* single = fits.size() == 1 && fits[0].ok ? &fits[0] : nullptr;
  if (single) {
    const BundleResult& ba = single->ba;
    r.found = true;
    r.lambda = ba.state.lambda;
    r.focal_px = ba.state.focal * frame.scale;
    r.focal_sigma_px = ba.focal_sigma ? std::optional<double>(*ba.focal_sigma * frame.scale) : std::nullopt;
    r.centre_px = frame.center + frame.scale * ba.state.centre;
    if (o.fit_centre && ba.centre_sigma) r.centre_sigma_px = *ba.centre_sigma * frame.scale;
    r.rms_px = ba.residual_sigma_px;
    r.lambda_sigma_covariance = ba.lambda_sigma;
    r.lambda_sigma_fit = ba.lambda_sigma_fit ? ba.lambda_sigma_fit : ba.lambda_sigma;
    if (!ba.lambda_sigma) r.reason = ba.covariance_failure;
  } else if (!window_lambdas.empty()) {
    const Pooled p = pool(window_lambdas);
    r.found = true;
    r.lambda = p.value;
    r.lambda_sigma_covariance = p.sigma;
    r.lambda_sigma_fit = p.sigma;
    std::vector<double> rms;
    std::vector<std::pair<double, double>> focals;  // (f, σ) of the windows that gave a σ
    for (const auto& f : fits) {
      if (!f.ok) continue;
      rms.push_back(f.ba.residual_sigma_px);
      if (f.ba.focal_sigma) focals.emplace_back(f.ba.state.focal, *f.ba.focal_sigma);
    }
    if (!focals.empty()) {
      const Pooled pf = pool(focals);
      r.focal_px = pf.value * frame.scale;
      r.focal_sigma_px = std::max(pf.sigma, pf.spread) * frame.scale;
    } else {
      for (const auto& f : fits)
        if (f.ok) r.focal_px = f.ba.state.focal * frame.scale;
    }
    r.centre_px = frame.center;
    r.rms_px = median(rms);
    if (window_lambdas.size() >= 2) r.lambda_sigma_spread = p.spread;
  } else {
    r.failure = fits.empty() ? "no views" : fits.front().failure;
    return;
  }

  // Halves: the views' first and second half (one window), or the windows' (several).
  const auto t1 = Clock::now();
  std::optional<std::pair<double, double>> half_a, half_b;
  if (single) {
    const int mid = n_views / 2;
    const auto a = refit_views(*single, 0, mid, frame, o);
    const auto b = refit_views(*single, mid, n_views, frame, o);
    if (a && a->lambda_sigma) half_a = std::make_pair(a->state.lambda, *a->lambda_sigma);
    if (b && b->lambda_sigma) half_b = std::make_pair(b->state.lambda, *b->lambda_sigma);
  } else if (window_lambdas.size() >= 2) {
    const size_t mid = window_lambdas.size() / 2;
    const Pooled a = pool({window_lambdas.begin(), window_lambdas.begin() + mid});
    const Pooled b = pool({window_lambdas.begin() + mid, window_lambdas.end()});
    half_a = std::make_pair(a.value, a.sigma);
    half_b = std::make_pair(b.value, b.sigma);
  }
  r.timing_ms.emplace_back("halves", ms_since(t1));
  if (half_a && half_b) {
    r.halves_lambda = std::array<double, 2>{half_a->first, half_b->first};
    r.halves_sigma = std::array<double, 2>{half_a->second, half_b->second};
    // One window: the part of the halves' difference that their σ's do not explain is a
    // systematic error the covariance cannot see (a lens the division model does not quite fit,
    // a stabilised video's warped crops). With an error of variance m² in each half,
    // Δ² ≈ σa² + σb² + 2m², and the whole estimate's share is m²/2 = (Δ² − σa² − σb²)/4.
    const double d = half_a->first - half_b->first;
    if (single)
      r.lambda_sigma_spread = 0.5 * std::sqrt(std::max(0.0, d * d - half_a->second * half_a->second -
                                                                  half_b->second * half_b->second));
  }
  // Several windows: their standard error already holds their scatter.
  if (r.lambda_sigma_covariance)
    r.lambda_sigma = single ? std::hypot(*r.lambda_sigma_covariance, r.lambda_sigma_spread.value_or(0.0))
                            : std::max(*r.lambda_sigma_covariance, r.lambda_sigma_spread.value_or(0.0));

  // The focal length: a forward-moving camera hardly fixes it (on rendered forward sequences
  // 112 ± 37 px against 288, while λ was within 0.003), so it is reported as determined only
  // when its σ is at most max_focal_sigma of it.
  r.focal_determined = r.focal_sigma_px && *r.focal_sigma_px <= o.max_focal_sigma * r.focal_px;

  // Determined?
  r.lambda_determined = false;
  if (!r.lambda_sigma) {
    if (r.reason.empty()) r.reason = "no standard deviation of lambda";
  } else if (!half_a || !half_b) {
    r.reason = "too few views to compare the two halves of the input";
  } else if (r.observations < o.min_explained * r.track_observations) {
    // A model that explains few of the tracks fits some of them by accident (on a rendered walk
    // with large steps the rotation model kept 8842 of 39000 observations, λ +0.26 ± 0.005
    // against −0.3): its covariance describes that subset, not the camera.
    r.reason = "the adjustment explains only " + fixed_text(100.0 * r.observations / r.track_observations, 0) +
               " % of the tracks' observations (the motion or the scene is not what the model assumes)";
  } else if (*r.lambda_sigma > o.max_lambda_sigma) {
    r.reason = "sigma(lambda) " + fixed_text(*r.lambda_sigma, 4) + " > " + fixed_text(o.max_lambda_sigma, 2) +
               ": the views do not fix the distortion";
  } else if (std::abs(half_a->first - half_b->first) >
             3.0 * std::hypot(half_a->second, half_b->second) + o.max_lambda_sigma) {
    r.reason = "the first and second halves of the views disagree about lambda: " + fixed_text(half_a->first, 3) + " +- " +
               fixed_text(half_a->second, 3) + " against " + fixed_text(half_b->first, 3) + " +- " + fixed_text(half_b->second, 3);
  } else {
    r.lambda_determined = true;
  }
}

CalibrateView& add_view(const LoadedImage& image, const FrameSource& source, const CalibrateOptions& o,
                        CalibrateResult* r, std::optional<double>* exif_focal) {
  const int w = image.grey.cols, h = image.grey.rows;
  if (r->views.empty()) {
    if (const auto why = imaging::calibration_size_mismatch(o.centre_px ? o.centre_size : std::nullopt, w, h))
      throw InputError(image.path + ": " + *why + " (--center)");
    r->frame = ImageFrame::for_image(w, h, o.centre_px);
    if (image.focal_35mm) *exif_focal = focal_px_from_35mm(*image.focal_35mm, w, h);
  } else if (w != r->frame.width || h != r->frame.height) {
    throw MixedSizesError(image.path + ": " + std::to_string(w) + "x" + std::to_string(h) + ", not the " +
                          std::to_string(r->frame.width) + "x" + std::to_string(r->frame.height) +
                          " of the first view: calibrate takes the views of one camera");
  }
  CalibrateView view;
  view.name = image.path;
  view.frame = source.index();
  r->views.push_back(view);
  return r->views.back();
}

int expected_views(const FrameSource& source, const CalibrateOptions& o) {
  return source.frame_count() ? (*source.frame_count() - o.frames.from + source.every() - 1) / source.every() : 0;
}

CalibrateResult calibrate(const std::string& input, const CalibrateOptions& options) {
  options.check();
  const auto source = open_frames(input, options.frames);
  return calibrate(*source, input, options);
}

CalibrateResult calibrate(FrameSource& source, const std::string& input, const CalibrateOptions& options) {
  options.check();
  if (options.board) return calibrate_board(source, input, options);
  const auto t0 = Clock::now();
  CalibrateResult r;
  r.input = input;
  r.video = source.is_video();
  r.every = source.every();

  PairOptions po = options.pair;
  po.estimate.model = ModelRequest::F;
  po.estimate.second_motion = false;
  po.guided = false;
  TrackBuilder builder;
  std::vector<PooledPairInput> neighbour_pairs;  // the pooled fallback's
  std::vector<std::unique_ptr<ImageFeatures>> recent;  // the last link_gap views
  std::optional<double> exif_focal;
  double match_ms = 0.0;
  const int total = expected_views(source, options);
  while (auto image = source.next()) {
    const int v = static_cast<int>(r.views.size());
    add_view(*image, source, options, &r, &exif_focal);
    auto current = std::make_unique<ImageFeatures>(std::move(*image), po);
    // The view before (its verified matches make the tracks) and, with link_gap 2, the one
    // before that (bridging a pair that failed, and lengthening the tracks).
    for (int gap = 1; gap <= options.link_gap && gap <= static_cast<int>(recent.size()); ++gap) {
      const auto tm = Clock::now();
      const PairOutcome outcome = match_pair(*recent[recent.size() - gap], *current, po);
      match_ms += ms_since(tm);
      const int verified = add_verified_matches(outcome, v - gap, v, &builder);
      if (gap == 1) {
        r.views[v - 1].matches_next = verified;
        ++(verified > 0 ? r.pairs_verified : r.pairs_failed);
        if (!r.video && options.pooled_fallback)
          if (auto p = pooled_pair(outcome, v - 1, v)) neighbour_pairs.push_back(std::move(*p));
      }
    }
    builder.forget_views_before(v - options.link_gap);
    recent.push_back(std::move(current));
    if (static_cast<int>(recent.size()) > options.link_gap) recent.erase(recent.begin());
    if (options.progress) options.progress("match", v + 1, total);
  }
  r.frames_read = static_cast<int>(r.views.size());
  r.frames_failed = source.failed_frames();
  r.timing_ms.emplace_back("match", match_ms);
  r.timing_ms.emplace_back("read_detect", ms_since(t0) - match_ms);
  if (r.views.size() < 3) {
    r.failure = "fewer than three views";
  } else {
    std::optional<double> focal = options.focal_px;
    r.focal_source = focal ? "option" : exif_focal ? "exif_35mm" : "data";
    if (!focal) focal = exif_focal;
    calibrate_from_tracks(builder.tracks(options.min_track_views), static_cast<int>(r.views.size()), focal, options, &r);
  }
  // A folder (unordered, or too few shared points for tracks) whose tracks do not determine λ:
  // its verified neighbour pairs pooled, each with its own model and one λ.
  if (!r.video && options.pooled_fallback && !(r.found && r.lambda_determined) && neighbour_pairs.size() >= 2) {
    const auto tp = Clock::now();
    const double threshold = std::max(po.estimate.threshold.f_px, po.estimate.threshold.h_px);
    const PooledLambda p = estimate_pooled_lambda(neighbour_pairs, r.frame, pooled_options(options, threshold));
    r.timing_ms.emplace_back("pooled", ms_since(tp));
    if (p.lambda_determined) {
      apply_pooled(p, "pooled_pairs", &r);
    } else {
      r.pooled = p;
      const std::string why = p.found ? p.reason : p.failure;
      if (r.found) r.reason += "; pooled pairs: " + why;
      else r.failure += "; pooled pairs: " + why;
    }
  }
  r.timing_ms.emplace_back("total", ms_since(t0));
  return r;
}

}  // namespace radmatch
