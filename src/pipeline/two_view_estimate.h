// The typed result of a two-view estimate (pipeline/estimate_pipeline.h): the models found,
// by kind, with their λ's, inliers and errors, the seed score, the model selection with its
// reason, the correspondences seen and the stage times. JSON is made from it only in
// src/report/ (the README's "The JSON report").
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/image_frame.h"
#include "geometry/model_kind.h"

namespace radmatch {

// An image of the estimate: its path (for the report) and its frame.
struct ImageInfo : ImageFrame {
  std::string path;
};

// Is the estimated distortion worth its parameters? MSAC costs (px², over all
// correspondences, at the model's threshold) of the refined pinhole and distortion models; the
// distortion is kept when the cost drops by more than the penalty (BIC: extra parameters ×
// σ̂² × ln(inliers), σ̂ the distortion model's RMS inlier error; when λ is not determined, at
// least a tenth of the pinhole cost).
// The separate-λ test (ModelEstimate::separate_test) in the same fields: pinhole_cost is the
// shared model's, NaN when the two λ's were so far apart (lambda_difference_sigmas) that the
// shared model was not refitted.
struct DistortionTest {
  double pinhole_cost = 0.0, distortion_cost = 0.0, penalty = 0.0;
  bool distortion_kept = true;
  std::optional<double> lambda_difference_sigmas;  // the separate test: |λ1 − λ2| / σ(λ1 − λ2)
};

// How sure a model's λ is. sigma: standard deviations of (λ1, λ2) from the final refinement
// (refine/refine.h: the covariance at the optimum scaled by the residual variance; infinite
// when the data do not fix λ at all), combined in quadrature with sigma_center and sigma_misfit; absent for the
// pinhole family or without refinement.
// sigma_center: shared λ only, the part of sigma that comes from the distortion centre, which
// radmatch fixes at the image centre while a real lens's lies near it
// (EstimateOptions::center_sigma). sigma_fit: sigma without it, the fit's own (set with
// sigma): what comparisons of two λ's of one pair use, since one centre moves both alike.
// fitted: the distortion model's (λ1, λ2) at which sigma was taken (the reported λ's are 0
// when the distortion test kept the pinhole model).
// determined: false when sigma exceeds EstimateOptions::max_lambda_sigma, when RANSAC's samples
// were unlikely to contain an outlier-free one, or when F and H disagree about λ — then the λ
// of the model (pinhole or not, as the distortion test chose) is no measurement of the lens,
// and a pinhole model's λ = 0 means "cannot tell", not "no distortion"; reason says why.
struct LambdaCertainty {
  std::optional<Eigen::Vector2d> sigma;
  std::optional<Eigen::Vector2d> sigma_fit;
  std::optional<Eigen::Vector2d> sigma_center;
  // sigma_center_images: the centre part per image (row i: image i + 1's centre; columns λ1,
  // λ2), when each image's centre is its own nuisance (EstimateOptions::same_camera false).
  std::optional<Eigen::Matrix2d> sigma_center_images;
  // sigma_misfit: the model-misfit part of sigma (lambda_checks.cpp): λ's move when a second
  // radial term μ r⁴ is freed, when μ is significant (radial_mu against radial_mu_sigma), else 0.
  std::optional<Eigen::Vector2d> sigma_misfit;
  double radial_mu = 0.0, radial_mu_sigma = 0.0;
  std::optional<Eigen::Vector2d> fitted;
  std::optional<double> sigma_difference;  // separate λ's: σ(λ1 − λ2) by the fit, with its covariance
  bool determined = true;
  std::string reason;
};

// The E family (EstimateOptions::essential()): the F model's essential matrix and relative
// pose. E ~ [t]×R, r2ᵀ E r1 = 0 on the calibrated rays r = (x_n / f, 1 + λ|x_n|²) (solvers/e5.h),
// F = K2⁻ᵀ E K1⁻¹ (the ModelEstimate's matrix).
struct EssentialEstimate {
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();  // [t]×R with unit Frobenius norm
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // X2 = R X1 + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // unit length
  double rotation_deg = 0.0;                        // the angle of R
  // Camera 2's centre seen from camera 1 (−Rᵀt, unit): azimuth atan2(x, z) and elevation
  // asin(−y) (y points down), degrees.
  Eigen::Vector3d baseline = Eigen::Vector3d::Zero();
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  Eigen::Vector2d focal_px = Eigen::Vector2d::Zero();
  int in_front = 0;  // inliers triangulated in front of both cameras by (R, t)
};

// One estimated model (F or H) in the convention of docs/conventions.md.
struct ModelEstimate {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  // unit Frobenius norm
  double lambda1 = 0.0, lambda2 = 0.0;               // normalised units
  double lambda_px1 = 0.0, lambda_px2 = 0.0;         // λ / s²
  std::string solver;
  // The robust search of the pinhole model, "radmatch" or "usac_magsac" (EstimateOptions::
  // pinhole_search); empty when no pinhole search ran (E family, λ fixed by voting).
  std::string pinhole_search;
  int inliers = 0;
  double rms_px = 0.0;                    // RMS inlier error, distorted pixels
  std::optional<double> rms_px_initial;   // before refinement, when refinement ran
  std::optional<int> inliers_initial;
  double threshold_px = 0.0;
  int iterations = 0;
  std::vector<int> inlier_indices;        // into the estimate's matches
  // Within the threshold, but each moved λ by more than a standard deviation, so left out of
  // the fit and of the inliers (RefinementOptions::influence_limit_sigmas); sorted.
  std::vector<int> influential_indices;
  std::optional<DistortionTest> distortion_test;
  // Separate distortion: is λ1 ≠ λ2 worth its parameter? pinhole_cost here is the shared-λ
  // model's cost, distortion_kept means the separate λ's were kept (else λ1 = λ2).
  std::optional<DistortionTest> separate_test;
  std::optional<Eigen::Vector2d> voted_lambda;  // kernel voting's (λ1, λ2), when it chose λ
  LambdaCertainty lambda_certainty;
  std::optional<EssentialEstimate> essential;  // the F family estimated as E
};

struct MatchRecord {
  Eigen::Vector2d x1, x2;  // pixels of the original images
};

// `auto`: which model and why.
struct ModelSelection {
  ModelKind kind = ModelKind::F;
  std::string reason;
};

// Stage name and milliseconds, in order; "total" last.
using StageTimes = std::vector<std::pair<std::string, double>>;

// The "total" of stage times (0 without one).
inline double total_ms(const StageTimes& timing) {
  for (const auto& [stage, ms] : timing)
    if (stage == "total") return ms;
  return 0.0;
}

enum class LambdaSelection { Ransac, Voting };
const char* lambda_selection_name(LambdaSelection s);

// How RANSAC drew its samples: uniformly, or by PROSAC in the order of the match scores.
enum class Sampling { Uniform, Prosac };
const char* sampling_name(Sampling s);  // "uniform", "prosac"

// The next motion of a pair whose reported model does not determine λ: an H searched among
// the correspondences outside its inliers (EstimateOptions::second_motion). A planar
// object moving in front of a static background is seen through the same lens, so its λ, when
// determined, measures the lens the background could not.
struct SecondMotion {
  int remaining = 0;                  // correspondences searched (not the reported model's inliers)
  std::optional<ModelEstimate> model;  // kind H, inlier_indices into the estimate's matches
  std::string failure;                // why no H, when !model
};

// λ of the lens as a pair measured it: (λ1, λ2), their standard deviations, and which model.
struct LensLambda {
  Eigen::Vector2d lambda = Eigen::Vector2d::Zero(), sigma = Eigen::Vector2d::Zero();
  std::string source;  // "F", "E" or "H" (the reported model), or "second_motion"
};

struct TwoViewEstimate {
  std::vector<ImageInfo> images;  // the two images
  DistortionMode distortion = DistortionMode::Shared;
  bool rig = false;  // EstimateOptions::rig: two cameras (the report says when one λ is assumed for both)
  bool same_camera = false;       // EstimateOptions::same_camera
  std::string cameras_evidence;   // EstimateOptions::cameras_evidence
  LambdaSelection lambda_selection = LambdaSelection::Ransac;
  Sampling sampling = Sampling::Uniform;  // of every RANSAC of the estimate
  std::map<ModelKind, ModelEstimate> models;
  // The focal lengths (pixels) of the E family: the kind F is then E (kind_name).
  std::optional<Eigen::Vector2d> focal_px;
  std::string focal_source;  // "option" or "exif_35mm" (EstimateOptions::focal_source)
  // "E" for kind F when the E family was estimated, else model_kind_name.
  const char* kind_name(ModelKind kind) const {
    return kind == ModelKind::F && focal_px ? "E" : model_kind_name(kind);
  }
  std::map<ModelKind, std::string> failures;  // why a family found no model
  std::optional<double> seed_score;           // H inliers / F inliers
  std::optional<ModelSelection> selection;
  std::optional<SecondMotion> second_motion;  // searched when the reported λ is not determined
  std::vector<MatchRecord> matches;  // every correspondence the estimate saw
  StageTimes timing_ms;
  bool found = false;    // the requested model (for auto: the selected one) was found
  std::string failure;   // why not, when !found

  const ModelEstimate* model(ModelKind kind) const {
    const auto it = models.find(kind);
    return it == models.end() ? nullptr : &it->second;
  }
  // The model a user acts on: the selected one, else F, else H; none if nothing was found.
  std::optional<ModelKind> reported_kind() const;
  const ModelEstimate* reported_model() const {
    const auto k = reported_kind();
    return k ? model(*k) : nullptr;
  }
  // The determined λ of the reported model, else of the second motion; none when neither
  // determines it (or has no standard deviation: no refinement).
  std::optional<LensLambda> lens_lambda() const;
};

}  // namespace radmatch
