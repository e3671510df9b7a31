// Robust two-view estimation from correspondences in pixels: the layer under `radmatch
// estimate`, `pair` and `rank`. RANSAC (or kernel voting for λ, then RANSAC), LM refinement,
// re-evaluation of the inliers, the seed score, and the report.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "geometry/lambda_range.h"
#include "geometry/two_view_data.h"
#include "pipeline/two_view_estimate.h"
#include "solvers/registry.h"

namespace radmatch {

// E: the F family as an essential matrix (needs the focal lengths, EstimateOptions::focal1_px).
enum class ModelRequest { F, H, FH, Auto, E };

// Inlier thresholds in pixels of the distorted images (geometry/pixel_error.h).
struct Thresholds {
  double f_px = 2.0;  // F: Sampson-corrected distance through distortion
  double h_px = 3.0;  // H: the geometric error (h_distance2; near the identity the transfer RMS)
  double of(ModelKind kind) const { return kind == ModelKind::F ? f_px : h_px; }
};

// The random search (robust/ransac.h): adaptive termination, its cap, the seed.
struct SearchOptions {
  double confidence = 0.999;
  int max_iterations = 10000;
  uint64_t seed = 0;
  // F's (H's) RANSAC stops early when no F (H) with this many inliers is likely to exist
  // (RansacOptions::min_inliers_of_interest); 0: off.
  int f_min_inliers_of_interest = 0;
  int h_min_inliers_of_interest = 0;
};

// The robust search of a pinhole model (λ = 0): the distortion test's pinhole alternative and
// --distortion none. Radmatch: its own LO-RANSAC (robust/ransac.h); Usac: OpenCV's USAC with
// MAGSAC++ scoring (usac_pinhole.h). Either model is then refined by radmatch's LM on the
// inliers by radmatch's residuals. The E family (focal lengths) always uses radmatch's.
enum class PinholeSearch { Radmatch, Usac };
const char* pinhole_search_name(PinholeSearch s);  // "radmatch", "usac_magsac"
PinholeSearch parse_pinhole_search(const std::string& name);  // throws OptionError
// Per family and use, chosen by measurement (README.md, "Pinhole search"; bench_estimate_real,
// the clean pairs against USAC's own error). --distortion none: USAC for H (the same errors as
// radmatch's, BruggeTower 4.63 -> 3.67 px, in about half the time); radmatch's own for F
// (USAC's start ends on booksh 1.28 -> 2.97 px and kampa 1.84 -> 16.1 px after the same
// refinement: 4 -> 2 of 6 no worse than USAC). The distortion test: radmatch's own for both
// (USAC's starts: clean booksh 1.28 -> 2.97 px, adam's shared copy 1.52 -> 2.56 px; clean
// pairs no worse than USAC 9 -> 8 of 11).
struct PinholeSearches {
  // --distortion none: the family's own search.
  PinholeSearch f_none = PinholeSearch::Radmatch, h_none = PinholeSearch::Usac;
  // With λ estimated: the distortion test's pinhole alternative (also a second start of the
  // distortion model).
  PinholeSearch f_test = PinholeSearch::Radmatch, h_test = PinholeSearch::Radmatch;
  PinholeSearch of(ModelKind kind, DistortionMode mode) const {
    if (mode == DistortionMode::None) return kind == ModelKind::F ? f_none : h_none;
    return kind == ModelKind::F ? f_test : h_test;
  }
  // Both uses of one family.
  void set(ModelKind kind, PinholeSearch s) { (kind == ModelKind::F ? f_none : h_none) = (kind == ModelKind::F ? f_test : h_test) = s; }
};

// The final Levenberg–Marquardt refinement (refine/refine.h).
struct RefinementOptions {
  bool enabled = true;
  int max_iterations = 100;
  // A λ that one correspondence moves by more than this many of its standard deviations rests
  // on that correspondence: the most influential such inlier is left out of the fit and the
  // model refitted, one at a time, at most one in 100 of the inliers.
  // 0: off. (family_refinement.cpp, drop_influential.)
  double influence_limit_sigmas = 1.0;
};

// Every option of the robust estimation, one tree; check() is called by estimate_two_view.
// The name `--solver` takes for the E family's 6-point E + λ solver (solvers/e6l.h), which is
// not in the registry: it needs the focal lengths.
inline constexpr const char* kE6lSolver = "e6l";

struct EstimateOptions {
  ModelRequest model = ModelRequest::Auto;
  std::optional<DistortionMode> distortion;  // default: shared for equal sizes, else separate
  std::string solver;                        // force a solver (for the family of its kind)
  // The E family with a shared λ: hypotheses from the 6-point minimal solver (solver "e6l")
  // instead of the sampled-λ 5-point generator.
  bool essential_six_point() const { return essential() && solver == kE6lSolver; }
  Thresholds threshold;
  LambdaRange lambda_range;
  SearchOptions ransac;
  RefinementOptions refinement;
  LambdaSelection lambda_selection = LambdaSelection::Ransac;
  int voting_samples = 1000;
  double seed_score_cutoff = 0.8;  // auto: H when H inliers / F inliers reaches this
  // With distortion estimated by RANSAC: keep λ only when it lowers the cost by more than the
  // BIC penalty for its extra parameters, else report the refined pinhole model (λ = 0).
  bool distortion_test = true;
  PinholeSearches pinhole_search;
  // Fewer correspondences than this: no estimation at all ("too few matches"), e.g. radmatch
  // rank's pairs that could not reach --min-inliers anyway.
  int min_correspondences = 0;
  // λ is "determined" when its standard deviation from the refinement (both λ's for separate
  // distortion) is at most this, in normalised units (LambdaCertainty in two_view_estimate.h).
  double max_lambda_sigma = 0.02;
  // How far (one standard deviation, normalised units: a fraction of s) a lens's distortion
  // centre may lie from the assumed one: its effect on λ is part of λ's σ
  // (LambdaCertainty::sigma_center). 0: the centre is known exactly.
  double center_sigma = 0.02;
  // The distortion centres of image 1 and 2 in pixels, when the user knows them
  // (--center1/--center2): `pair` and `rank` put them in the ImageInfo of the input they build
  // from the images, and `estimate` in its input; a given centre is exact in λ's σ, only an
  // image whose centre is not given has a centre part.
  std::array<std::optional<Eigen::Vector2d>, 2> centers;
  // The image sizes those centres belong to, when they came from a calibration file
  // (`--center1 FILE`, imaging/camera_calibration.h): an image of another size is refused.
  std::array<std::optional<std::array<int, 2>>, 2> center_sizes;
  // Each image's own centre uncertainty on top of center_sigma's common one (normalised
  // units): the two images of a pair may come from two cameras (a stereo rig), whose
  // principal points differ (the EuRoC rig's by (12.8, 6.9) px = (0.034, 0.018) s), and on a
  // rig's near-identity geometry λ trades against that difference, not against a common
  // shift. `--rig` (two cameras, each centre on its own): center_sigma 0 and this 0.02; the
  // default, not knowing, 0.01; same_camera (`--same-camera`, one camera: the σ before issue
  // 37): none.
  double center_sigma_own = 0.0075;
  bool same_camera = false;
  // The user said the two images come from two cameras (`--rig`): the report says when one λ
  // is assumed for both (TwoViewEstimate::rig).
  bool rig = false;
  // Why the options say one camera or two when EXIF decided it (pair_pipeline.cpp: the two
  // photos' make, model and serial), e.g. "EXIF: Canon EOS 5D #123 and Canon EOS 5D #456"; empty
  // when the user said so (--rig, --same-camera) or nothing decided it.
  std::string cameras_evidence;
  // The model-misfit part of λ's σ (lambda_checks.cpp): λ's move when a second radial term
  // μ r⁴ is freed, where the residuals show such structure, adds in quadrature.
  bool misfit_sigma = true;
  // DEGENSAC for F from 7-point samples (the default generators, robust/degeneracy.h): samples
  // dominated by a plane are completed by plane and parallax. Off: the search as before it.
  bool degeneracy_check = true;
  // When the reported model does not determine λ (a static background that barely moved), an
  // H is searched among the correspondences outside its inliers (TwoViewEstimate::second_motion:
  // a planar object that moved in front of it); its λ, when determined, is the lens's.
  bool second_motion = true;
  // The focal lengths of the two cameras in pixels (both or neither). With them, every request
  // but F estimates the E family in place of F (essential(): E + λ, reported with R, t).
  std::optional<double> focal1_px, focal2_px;
  // Where they came from, for the report: "option" (given) or "exif_35mm" (pair's EXIF focal).
  std::string focal_source = "option";
  bool essential() const { return focal1_px && focal2_px && model != ModelRequest::F; }

  // Throws OptionError (io/errors.h) naming the first option out of its range: thresholds
  // finite and positive, confidence in (0, 1), iterations and voting samples ≥ 1, a valid λ
  // range, the seed-score cutoff in [0, 1], a known solver that fits the distortion, focal
  // lengths finite and positive, both or neither, and present for model E.
  void check() const;
};

struct EstimateInput {
  ImageInfo image1, image2;              // sizes, centres, scales (paths for the report)
  std::vector<Eigen::Vector2d> x1, x2;   // pixels of the original images
  // Optional match qualities, one per correspondence, finite, higher = better (SIFT's
  // 1 − distance ratio, NCC, a column of MATCHES): every RANSAC then samples by PROSAC in
  // this order (robust/ransac.h), ties in a random order of the seed. Empty, or all equal:
  // uniform sampling.
  std::vector<double> scores;
};

// The correspondences in each image's normalised units, x_n = (x − c)/s, with the scales: what
// the estimators and the refinement work on.
TwoViewData normalised_data(const EstimateInput& input);

// The PROSAC order of the scores: indices by decreasing score, ties in a random order
// (deterministic for the seed); empty when there are no scores or all are equal. Throws
// InputError when a score is not finite.
std::vector<int> quality_order(const std::vector<double>& scores, uint64_t seed);

DistortionMode default_distortion(const ImageInfo& a, const ImageInfo& b);
// The solver a family uses under these options; throws InputError for an unknown solver or
// one that does not fit the family.
const SolverInfo& choose_solver(ModelKind kind, DistortionMode mode, const EstimateOptions& options);

// What a family's search needs under these options: its sampler's sample, the points that
// determine its model (a model is found only with more inliers than these: 5 for H + λ even when
// a 4-point sampled-λ generator draws the hypotheses), the correspondences it needs at least
// (one more; with kernel voting also the voter's sample), and the solver to name for it.
struct FamilySampleSizes {
  int sample = 0, determining = 0, needed = 0;
  std::string solver;
};
FamilySampleSizes family_sample_sizes(ModelKind kind, DistortionMode mode, const EstimateOptions& options);

// The correspondences every family the options ask for needs (family_sample_sizes): fewer is
// bad input, not "no model". Throws InputError("SOURCE: N correspondences, fewer than the M
// that F with solver NAME needs (...)").
void require_minimal_sample(const EstimateInput& input, const EstimateOptions& options, const std::string& source);

// Throws InputError naming the image when a given centre (EstimateOptions::centers[which − 1])
// lies outside its width × height image, or came from a calibration of another size.
void check_given_center(const std::string& image, int width, int height, const EstimateOptions& options, int which);

TwoViewEstimate estimate_two_view(const EstimateInput& input, const EstimateOptions& options);

// The E family's focal lengths (f1, f2) in normalised units (f_px / s of each image) when the
// options ask for E and `kind` is F; none otherwise.
std::optional<Eigen::Vector2d> essential_focal(const EstimateOptions& options, const TwoViewData& data, ModelKind kind);

// One family on a subset of the correspondences (all when `subset` is empty).
struct FamilyResult {
  bool found = false;
  std::string failure;
  TwoViewModel model;
  std::vector<int> inliers;  // indices into the full input
  int iterations = 0;
  int found_at = 0;  // RANSAC's iteration that drew the best model's sample
  // DEGENSAC (the main search only): H-degenerate best samples completed, and how many of the
  // completed models became the new best.
  int completions = 0, completions_kept = 0;
  // Within the threshold but left out of the fit and of `inliers`, sorted
  // (RefinementOptions::influence_limit_sigmas).
  std::vector<int> influential;
  double rms_initial = 0.0, rms_final = 0.0;
  int inliers_initial = 0;
  bool refined = false;
  std::string solver;
  // Which search gave the pinhole model (pinhole_search_name), empty when none ran: the main
  // search's with --distortion none, the distortion test's pinhole alternative's otherwise.
  std::string pinhole_search;
  std::optional<Eigen::Vector2d> voted_lambda;
  std::optional<DistortionTest> distortion_test;
  // Separate distortion: the shared-λ model against the separate one (pinhole_cost holds
  // the shared model's cost, NaN when it was not refitted; distortion_kept: the separate λ's
  // were kept; lambda_difference_sigmas).
  std::optional<DistortionTest> separate_test;
  LambdaCertainty lambda;
};
// quality_order: PROSAC's order of all of `data` (indices best first, quality_order() above),
// restricted to the subset here; empty: uniform sampling.
FamilyResult estimate_family(const TwoViewData& data, const std::vector<int>& subset, ModelKind kind,
                             DistortionMode mode, const EstimateOptions& options,
                             const std::vector<int>& quality_order = {});

}  // namespace radmatch
