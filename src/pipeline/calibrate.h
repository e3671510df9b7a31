// `radmatch calibrate`: the lens of one camera from many views of a static scene (a video or a
// folder of its images). Neighbouring views are matched and verified as `pair` does
// (pair_pipeline.h: correlation windows first, SIFT where they fail; the F model with λ), the
// verified matches chained into tracks (tracks.h), and each window of views bundle-adjusted with
// one shared λ and one focal length (refine/bundle_adjustment.h) from the best of a few starts
// (calibrate_init.h). Two views of a forward-moving camera cannot fix λ (the epipole near the
// centre: distortion moves points along their epipolar lines); three and more views of the same
// points can.
//
// How sure λ is: σ from the joint covariance (with the distortion centre as a nuisance unless it
// is fitted), and the spread of independent estimates: the two halves of the views (one window)
// or the windows (long inputs). λ is not determined when σ exceeds max_lambda_sigma, when the
// halves disagree beyond their σ's, when the camera does not move, or when the covariance is
// rank-deficient.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "features/board_corners.h"
#include "features/frame_source.h"
#include "io/errors.h"
#include "geometry/image_frame.h"
#include "pipeline/pair_pipeline.h"
#include "pipeline/pooled_lambda.h"
#include "pipeline/tracks.h"
#include "pipeline/two_view_estimate.h"

namespace radmatch {

struct CalibrateOptions {
  // every 0, automatic: every frame of a folder, about 6 views a second of a video.
  FrameSelection frames{.every = 0, .from = 0, .to = std::nullopt};
  PairOptions pair;                             // the neighbouring views' front end and F estimate
  std::optional<double> focal_px;               // a known focal length (pixels); else EXIF, else the data
  std::optional<Eigen::Vector2d> centre_px;     // the distortion centre (default: the image centre)
  std::optional<std::array<int, 2>> centre_size;  // the image size of centre_px's calibration, when from one
  bool fit_centre = false;                      // estimate the centre
  double centre_sigma = 0.02;                   // held centre's uncertainty, normalised units
  double max_lambda_sigma = 0.02;
  double max_focal_sigma = 0.05;                // the focal length is determined when σ ≤ this share of it
  int min_track_views = 3;
  int link_gap = 2;                             // each view is matched with the link_gap views before it
  int window_views = 100;                       // views per bundle adjustment
  double outlier_px = 3.0;                      // observations beyond this leave the adjustment
  double min_motion_px = 2.0;                   // median track motion below this: a static camera
  double min_explained = 0.5;                   // share of the tracks' observations the adjustment must keep
  double lambda_min = -1.0, lambda_max = 0.5;   // λ's bounds in the adjustment
  // A chessboard of this many inner corners in the views: λ from the board's corners instead of
  // tracks (calibrate_pooled.h), each pair of consecutive views with the whole board an H, all
  // with one λ.
  std::optional<BoardSize> board;
  // A folder whose tracks do not determine λ: the pooled estimate over its verified neighbour
  // pairs (each its own F, one λ; pooled_lambda.h) is tried, and reported when it determines λ.
  bool pooled_fallback = true;
  // Called after each matched pair and each adjusted window: stage, done, total (total 0: unknown).
  std::function<void(const std::string&, int, int)> progress;

  void check() const;  // throws OptionError naming the option
};

struct CalibrateView {
  std::string name;     // path, or VIDEO#frame
  int frame = 0;        // frame number in the input
  int observations = 0;  // in the final adjustment
  double rms_px = 0.0;
  bool used = false;    // placed in an adjustment
  int matches_next = 0;  // verified matches with the next view
  int board_corners = 0;  // with CalibrateOptions::board: the board's corners found (0: no board)
};

struct CalibrateWindow {
  int first_view = 0, views = 0, placed = 0, tracks = 0, observations = 0;
  int track_observations = 0;  // of the window's tracks in its views: what the adjustment could have kept
  double lambda = 0.0, focal = 0.0, rms_px = 0.0;
  std::optional<double> lambda_sigma;
  bool rotation_only = false;  // the camera only turned: the rotation model was chosen
  std::string failure;  // why the window gave no estimate
};

struct CalibrateResult {
  std::string input;
  // How λ was estimated: "tracks" (the bundle adjustment), "board" (a chessboard's
  // corners, pairs pooled) or "pooled_pairs" (the verified neighbour pairs, pooled).
  std::string method = "tracks";
  std::optional<PooledLambda> pooled;  // the pooled estimate, when one ran
  bool video = false;
  int every = 1;  // the step between the frames used
  ImageFrame frame;
  int frames_read = 0, frames_failed = 0;  // failed: frames that did not decode (skipped)
  std::vector<CalibrateView> views;
  std::vector<CalibrateWindow> windows;
  int pairs_verified = 0, pairs_failed = 0;
  int tracks = 0, observations = 0;  // tracks of ≥ min_track_views views, their observations used
  int track_observations = 0;        // the windows' tracks' observations (observations: those kept)
  double median_motion_px = 0.0;

  bool found = false;     // an adjustment converged
  std::string failure;    // why not
  double lambda = 0.0;
  std::optional<double> lambda_sigma;      // reported: max of the covariance's and the halves' spread
  std::optional<double> lambda_sigma_fit;  // the covariance's, the centre held exactly
  std::optional<double> lambda_sigma_covariance;  // the covariance's, the centre a nuisance (or fitted)
  std::optional<double> lambda_sigma_spread;      // half the halves' difference (or the windows' standard error)
  std::optional<std::array<double, 2>> halves_lambda, halves_sigma;
  bool lambda_determined = false;
  std::string reason;  // when not determined
  double focal_px = 0.0;
  std::optional<double> focal_sigma_px;
  std::string focal_source;  // "option", "exif_35mm" or "data"
  bool focal_determined = false;  // its σ is at most max_focal_sigma of it
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> centre_sigma_px;
  bool centre_fitted = false;
  double rms_px = 0.0;
  StageTimes timing_ms;

  double lambda_px() const { return frame.lambda_px(lambda); }
};

// Views of different sizes: not the frames of one camera.
struct MixedSizesError : InputError {
  using InputError::InputError;
};

// The next view of `source` into result->views (its name and frame number): the first sets
// result->frame (its size, the centre given or the image centre) and `exif_focal` (pixels, from
// its EXIF 35 mm focal length, when it has one). Throws InputError naming the image when the
// centre came from a calibration of another size (CalibrateOptions::centre_size), and
// MixedSizesError when a later view's size is not the first's.
CalibrateView& add_view(const LoadedImage& image, const FrameSource& source, const CalibrateOptions& options,
                        CalibrateResult* result, std::optional<double>* exif_focal);
// The views `source` will give (0: unknown), for progress.
int expected_views(const FrameSource& source, const CalibrateOptions& options);

// Throws InputError/IoError for input that cannot be read (see open_frames), MixedSizesError for
// views of different sizes.
CalibrateResult calibrate(const std::string& input, const CalibrateOptions& options);
// The same on frames already opened (open_image_list: `undistort --estimate`'s inputs); `input`
// names them in the result.
CalibrateResult calibrate(FrameSource& source, const std::string& input, const CalibrateOptions& options);

// The bundle adjustment part alone, on tracks already built (views 0 … n_views − 1): fills the
// estimate fields of `result` (found … rms_px, windows, views' residuals). calibrate() calls it
// once the tracks are built; `result->frame` must be set.
void calibrate_from_tracks(const std::vector<Track>& tracks, int n_views, std::optional<double> focal_guess,
                           const CalibrateOptions& options, CalibrateResult* result);

}  // namespace radmatch
