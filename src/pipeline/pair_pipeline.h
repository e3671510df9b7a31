// Two photos in, verified matches and the two-view geometry with lens distortion out: the
// layer under `radmatch pair`. Interest points and putative matches (correlation windows or
// SIFT descriptors, src/features/), then estimate_two_view. With the `auto` matcher the
// correlation matcher runs first and SIFT takes over when it verifies too few matches.
#pragma once

#include <array>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "features/coarse_motion.h"
#include "features/feature_cache.h"
#include "features/image_io.h"
#include "features/keypoints.h"
#include "features/motion_consensus.h"
#include "features/ncc_matcher.h"
#include "features/sift_matcher.h"
#include "pipeline/estimate_pipeline.h"

namespace radmatch {

enum class MatcherKind { Ncc, Sift, Auto };
const char* matcher_name(MatcherKind kind);

struct PairOptions {
  MatcherKind matcher = MatcherKind::Auto;
  HarrisOptions harris;
  NccOptions ncc;
  SiftOptions sift;
  bool consensus_filter = true;  // NCC: drop matches whose motion no neighbour shares
  // NCC: centre the windows where the motion found on a coarse pyramid level takes each point
  // (features/coarse_motion.h), unless the caller gave NccOptions::motion.
  bool coarse_to_fine = true;
  CoarseOptions coarse;
  // auto: the correlation attempt is skipped when the coarse motion turns or scales the image
  // more than this. Image 2's patches are turned and scaled by the coarse similarity
  // (CoarseMotion::patch_warp), but the corners are detected at one scale: at 1.46× (adam's
  // separate-λ copy) correlation verified 118 matches and rank's seed score fell from SIFT's
  // 0.91 to 0.76 with λ no longer determined. SIFT is not bothered.
  double ncc_max_rotation_deg = 20.0;
  double ncc_max_scale_change = 1.25;
  // Guided re-matching after a SIFT model: every Harris corner of image 1
  // correlated with the corners of image 2 near where the reported model's inliers move
  // (MotionField over them; for H, the model's transfer itself) that pass the model's inlier
  // test, added to the putative matches, and the pair estimated once more on all of them.
  // λ is then determined only where the first estimate determined it and the second agrees.
  // `radmatch pair` sets it (--no-guided clears it).
  bool guided = false;
  ConsensusOptions consensus;
  // auto: the correlation matcher's result stands when the selected model has at least this
  // many inliers, they are at least this share of the putative matches, and they cover at
  // least this share of the 8×8 grid cells of image 1 that hold keypoints (the correlation
  // window can verify a region of small motion and miss the rest of the scene, which leaves
  // the model poorly determined: on the real pairs, NCC models covering 55-58 % of the cells
  // had 2-3× the ground-truth error of SIFT's, e.g. barrsmith 3.1 vs 0.94 px, adam 1.3 vs
  // 0.63 px; those covering 64 % and more were as good).
  int min_verified = 50;
  double min_verified_share = 0.5;
  double min_coverage = 0.6;
  // auto: RANSAC's iteration cap on the correlation attempt (a failing attempt would
  // otherwise run to the full cap before SIFT gets its turn).
  int ncc_attempt_max_iterations = 2000;
  EstimateOptions estimate;
  // When no focal lengths are given and both images carry EXIF's 35 mm equivalent focal
  // length: estimate the E family with the focal lengths it implies (focal_px_from_35mm),
  // reported with focal_source "exif_35mm" (`pair --exif-focal`). Not the default: E's λ
  // follows the focal length, and EXIF's whole millimetres are 1-2 % off (on a rendered
  // scene, f 1.5 % long moved λ from −0.301 to −0.361 with σ 0.003).
  bool exif_focal = false;

  // Throws OptionError (io/errors.h) naming the first option out of its range (the front
  // end's, then estimate.check()); called by match_pair.
  void check() const;
};

// One matcher's attempt: keypoints, putative matches, the estimate on them.
struct PairAttempt {
  MatcherKind matcher = MatcherKind::Ncc;
  std::vector<Keypoint> k1, k2;
  std::vector<PutativeMatch> putative;  // what the estimation saw
  int raw_putative = 0;                 // before the consensus filter
  int guided_matches = -1;              // correlation matches added by guided re-matching (-1: not run)
  int inliers_before_guided = 0;        // the reported model's inliers before it
  std::string guided_skipped;           // why guided re-matching did not follow a SIFT model, when it was on
  double estimate_before_guided_ms = 0.0;  // the estimate that guided re-matching followed
  TwoViewEstimate estimate;
  double detect_ms = 0.0, match_ms = 0.0;
  int verified() const;  // inliers of the selected (or requested) model; 0 if none
  double coverage() const;  // see PairOptions::min_coverage
};

struct PairOutcome {
  PairAttempt result;                   // the attempt whose model is reported
  std::vector<PairAttempt> abandoned;   // auto: the correlation attempt SIFT replaced
  std::string fallback_reason;
  // Front-end facts of the reported attempt.
  MatcherKind matcher_requested = MatcherKind::Auto;
  std::array<int, 2> exif_orientation{1, 1};
  std::array<std::optional<double>, 2> exif_focal_35mm;  // mm, when the files have it
  std::array<int, 2> source_depth_bits{8, 8};
  std::optional<std::array<int, 2>> ncc_window;  // the correlation search window, when it ran
  std::optional<CoarseMotion> coarse_motion;     // the coarse-to-fine search's, when it ran
  // The whole pair's stages: decode (match_pair_files), the abandoned attempt's, the front
  // end's, the estimate's; "total" last.
  StageTimes timing_ms;

  const TwoViewEstimate& estimate() const { return result.estimate; }
  bool found() const { return result.estimate.found; }
};

// The per-image half of match_pair: Harris corners with their correlation patches, and SIFT
// features, each computed on first use and kept, so that an image in many pairs (radmatch
// rank) is worked on once. With a disk cache, Harris corners and SIFT features are read from
// it when there and written to it when computed. Thread-safe; not copyable (hold it by pointer).
class ImageFeatures {
 public:
  ImageFeatures(LoadedImage image, const PairOptions& options, const FeatureDiskCache* disk_cache = nullptr);
  ImageFeatures(const ImageFeatures&) = delete;
  ImageFeatures& operator=(const ImageFeatures&) = delete;

  const LoadedImage& image() const { return image_; }
  const std::vector<Keypoint>& harris() const;
  const NccPatches& ncc() const;  // patches of harris()
  const CoarseLevel& coarse() const;  // the coarse-to-fine search's level (PairOptions::coarse)
  const SiftFeatures& sift() const;
  // Milliseconds spent computing (or reading from the disk cache) the features so far.
  double detect_ms() const;
  // Feature sets read from the disk cache so far.
  int disk_hits() const;

 private:
  LoadedImage image_;
  HarrisOptions harris_options_;
  CoarseOptions coarse_options_;
  int patch_radius_;
  SiftOptions sift_options_;
  const FeatureDiskCache* disk_cache_;
  // Adds the time since `since` (and a disk-cache hit) to the counters.
  void account(std::chrono::steady_clock::time_point since, bool disk_hit) const;
  mutable std::once_flag harris_once_, ncc_once_, coarse_once_, sift_once_;
  mutable std::vector<Keypoint> harris_;
  mutable NccPatches ncc_;
  mutable CoarseLevel coarse_;
  mutable SiftFeatures sift_;
  mutable std::mutex ms_mutex_;
  mutable double ms_ = 0.0;
  mutable int disk_hits_ = 0;
};

// Throws InputError for images that cannot be worked on (too small, identical).
PairOutcome match_pair(const LoadedImage& image1, const LoadedImage& image2, const PairOptions& options);
// The same on features that may already be computed (built with the same options).
PairOutcome match_pair(const ImageFeatures& image1, const ImageFeatures& image2, const PairOptions& options);

// Loads both images (in parallel), then match_pair; the report gets the decode time too.
PairOutcome match_pair_files(const std::string& path1, const std::string& path2, const PairOptions& options,
                             LoadedImage* image1 = nullptr, LoadedImage* image2 = nullptr);

ImageInfo image_info_for(const LoadedImage& image);
// The attempt's putative matches as the estimation sees them (pixels, sub-pixel corrections
// applied, match scores for PROSAC), on images a and b.
EstimateInput estimate_input(const PairAttempt& attempt, const ImageInfo& a, const ImageInfo& b);

}  // namespace radmatch
