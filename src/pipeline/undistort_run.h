// `radmatch undistort` / `distort` as a library: where the distortion comes from (a λ, a
// report, or the inputs themselves), the batch run over the planned images (imaging/batch.h)
// and the run's record, the sidecar radmatch-COMMAND.json.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "camera/division_model.h"
#include "imaging/batch.h"
#include "imaging/warp_geometry.h"
#include "pipeline/calibrate.h"
#include "pipeline/folder_lambda.h"

namespace radmatch {

// The distortion of one image of a report (report/report_distortion.h reads it): λ of the
// report's selected model if present, else of F, else of H; the image's frame.
struct ReportDistortion {
  std::string model;  // "F" or "H"
  double lambda = 0.0;
  int width = 0, height = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double scale = 1.0;
};

// Where λ and the centre come from (exactly one of lambda, lambda_px, report, estimated),
// resolved per image size.
struct DistortionSource {
  std::optional<double> lambda;     // normalised units of each image (also the estimated λ)
  std::optional<double> lambda_px;  // pixels
  std::optional<Eigen::Vector2d> center;  // default: the image centre (not with a report)
  std::optional<std::array<int, 2>> center_size;  // the calibration's image size, when the centre came from one
  std::optional<ReportDistortion> report;
  std::string report_path;
  int report_image = 1;
  std::optional<FolderLambda> estimated;  // λ is its consensus
  std::optional<CalibrateResult> calibrated;  // or λ is calibrate's over the inputs (determined)
  std::vector<std::string> estimate_images;  // what its pair indices refer to

  // Throws InputError for a size other than the report's image or the centre's calibration, or a
  // centre outside the image.
  DivisionCamera camera_for(int width, int height) const;
};

// The planned inputs (to do and existing), sorted by path: the sequence whose neighbours
// estimate_inputs_lambda pairs up.
std::vector<std::string> images_by_path(const imaging::BatchPlan& plan);

struct InputsLambdaOptions {
  int max_pairs = 20;  // neighbouring pairs, spread evenly over the images
  std::function<void(const std::string& line)> on_pair_failure;  // "IMAGE1 IMAGE2: why"
  std::function<void(int finished, int total)> on_progress;
};

// calibrate (calibrate.h) over `images` in this order: one λ of many views. Views of different
// sizes: none (the pair consensus then pools per-image λ's).
std::optional<CalibrateResult> calibrate_inputs(const std::vector<std::string>& images, std::optional<BoardSize> board,
                                                const std::function<void(int done, int total)>& on_progress);

// The consensus λ of neighbouring pairs of `images` (radmatch pair, one λ for both images),
// or nothing when no pair gave one. Needs at least two images.
std::optional<FolderLambda> estimate_inputs_lambda(const std::vector<std::string>& images,
                                                   const InputsLambdaOptions& options);

struct WarpRunOptions {
  std::string command = "undistort";  // names the sidecar, radmatch-COMMAND.json
  std::string out_dir;
  imaging::WarpDirection direction = imaging::WarpDirection::Undistort;
  imaging::FitMode fit = imaging::FitMode::Same;
  imaging::BatchOptions batch;  // jobs, interpolation, encoding, stop flag, callbacks
};

// A video's frames (undistort VIDEO): which, and how many were read or failed to decode.
struct VideoWarp {
  std::string path;
  int every = 1, from = 0;
  std::optional<int> to;
  int frames_read = 0, frames_failed = 0;
};

struct WarpRun {
  imaging::BatchResult batch;
  std::optional<VideoWarp> video;  // the input was a video
  std::vector<imaging::RemapTableCache::Built> sizes;  // the tables built, one per image size
  // Outputs that could not be written (or became impossible), inputs that could not be read.
  bool output_failed() const;
  bool input_failed(const imaging::BatchPlan& plan) const;
};

// Creates the output folder (IoError if it cannot), reports plan.failed through
// options.batch.on_error and warps plan.todo.
WarpRun run_warp(const imaging::BatchPlan& plan, const DistortionSource& distortion, const WarpRunOptions& options);

// The frames of a video (streamed: a few times `jobs` frames held at a time) warped as images
// are, each to OUT/STEM_NNNNNN.EXT (NNNNNN its 0-based frame number; EXT "png" or "jpg").
// Throws InputError (not a video OpenCV opens), IoError (no output folder).
WarpRun run_video_warp(const std::string& video, const FrameSelection& frames, const std::string& extension,
                       const DistortionSource& distortion, const WarpRunOptions& options);

// The output of frame `frame` of `video`: OUT/STEM_NNNNNN.EXT.
std::string video_frame_output(const std::string& video, int frame, const std::string& extension,
                               const std::string& out_dir);

// The sidecar's path in the output folder.
std::string sidecar_path(const WarpRunOptions& options);

}  // namespace radmatch
