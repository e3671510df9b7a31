// Correlation-window putative matching (Fitzgibbon 2001 §7): every interest point of image 1
// against every point of image 2 inside a search window around the same position (or around
// where a predicted motion takes it, NccOptions::motion), accepted where the normalised
// cross-correlation of their neighbourhoods passes a threshold.
//
// Each point's patch is sampled once (bilinear, at its sub-pixel position, on a lightly
// smoothed image) and normalised to zero mean and unit norm, so the NCC of two patches is
// their dot product. Image-2 points are bucketed on a grid for the window query; image-1
// points are processed in parallel.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <vector>

#include "features/keypoints.h"

namespace radmatch {

struct PutativeMatch {
  int i1 = -1, i2 = -1;  // keypoint indices in image 1 and image 2
  float score = 0;       // NCC, or for descriptors 1 − distance ratio
  // Where the match puts the point in image 2, relative to keypoint i2 (NCC's sub-pixel
  // refinement; zero otherwise).
  float dx2 = 0, dy2 = 0;
};

// A smooth image motion known at a few anchor points (coarse-to-fine search,
// features/coarse_motion.h): any other point moves like its k nearest anchors (the
// coordinate-wise median of their displacements, so one wrong anchor among them does not
// count). Follows 3D parallax, rotation and scale as far as the anchors sample them.
struct MotionField {
  std::vector<Eigen::Vector2d> from, to;  // anchor positions in image 1 and image 2, pixels
  int k = 5;
  Eigen::Vector2d predict(const Eigen::Vector2d& x) const;
  MotionField inverse() const { return {to, from, k}; }
};

struct NccOptions {
  int patch_radius = 5;        // (2r+1)² neighbourhoods
  int window_width = 0;        // search window, full side in pixels; 0: default_ncc_window
  int window_height = 0;
  float threshold = 0.8f;      // minimum NCC
  // mutual: only pairs that are each other's best (the default: on rendered scenes it lifts
  // the true share of the putative matches from about 16 % to about 50 %); otherwise up to
  // max_candidates per image-1 point, those within candidate_margin of its best.
  bool mutual = true;
  int max_candidates = 3;
  float candidate_margin = 0.05f;
  // Move each match's image-2 point to where its neighbourhood aligns with image 1's patch
  // (sub-pixel, by Lucas–Kanade on the normalised patches): the two corners are located
  // independently, the correlation aligns the neighbourhoods themselves.
  bool refine_subpixel = true;
  // Where to centre the windows: where this motion takes each image-1 point (and its inverse
  // each image-2 point, for the mutual check); none: the same position.
  std::optional<MotionField> motion;
};

// 100 px for images up to 1 megapixel, growing with the square root of the area beyond.
int default_ncc_window(int width, int height);

// The per-image half of the correlation matcher: the lightly smoothed image and one
// zero-mean, unit-norm patch per keypoint (valid[i] false near the border or on a flat
// patch). Computed once per image, it serves every pair the image is in.
struct NccPatches {
  cv::Mat smoothed;  // CV_32F
  int radius = 0, dim = 0;
  std::vector<float> data;  // dim floats per keypoint
  std::vector<char> valid;
  // The patches' sampling grid: patch element (u, v) of keypoint x is the image at x + warp·(u, v)
  // (identity: the pixel grid). A pair's other image, turned by R and scaled by s, compares with
  // the patches of this one sampled at warp = s·R (warp_ncc_patches).
  Eigen::Matrix2d warp = Eigen::Matrix2d::Identity();
  const float* row(int i) const { return data.data() + static_cast<size_t>(i) * dim; }
};
NccPatches prepare_ncc(const cv::Mat& grey, const std::vector<Keypoint>& kps, int patch_radius);

// Whether windows on the grid `warp` (image offsets warp·(u, v)) differ enough from the pixel
// grid to be resampled: it turns them by more than 5° or scales an axis by more than 10 %
// (within that, unwarped 11×11 patches still compare and align).
bool patch_warp_matters(const Eigen::Matrix2d& warp);

// The patch grid for an image 2 that shows image 1 turned by rotation_deg (from x towards y)
// and scaled by `scale`: scale·R where patch_warp_matters, else the identity.
Eigen::Matrix2d similarity_patch_warp(double rotation_deg, double scale);

// The same image's patches resampled on the grid `warp` (bilinear, from base.smoothed): an
// image 2 that shows image 1 turned and scaled by warp compares with image 1's unwarped
// patches; matching and sub-pixel alignment then follow the warped grid.
NccPatches warp_ncc_patches(const NccPatches& base, const std::vector<Keypoint>& kps, const Eigen::Matrix2d& warp);

// Image 1's patches resampled each on its own grid: patch element (u, v) of keypoint i is the
// image at x_i + warps[i]·(u, v). With warps[i] the inverse of the local affine map from image
// 1 to image 2 at x_i (a homography's, through the distortion), each patch is what image 2's
// unwarped patch at the corresponding point shows, so these serve as match_ncc_guided's p1
// (its templates) against image 2's unwarped patches. The result's `warp` stays the identity.
NccPatches warp_ncc_templates(const NccPatches& base, const std::vector<Keypoint>& kps,
                              const std::vector<Eigen::Matrix2d>& warps);

// Matching on prepared images (patch radii must agree); match_ncc prepares both and calls this.
std::vector<PutativeMatch> match_ncc_prepared(const NccPatches& p1, const std::vector<Keypoint>& k1,
                                              const NccPatches& p2, const std::vector<Keypoint>& k2,
                                              const NccOptions& options);

// Guided matching (after a first model): for each image-1 point x, the best-correlating
// image-2 point y inside the window centred at predict(x) with admissible(x, y) (e.g. the
// model's inlier test), then one match per image-2 point (its best), with sub-pixel peaks.
std::vector<PutativeMatch> match_ncc_guided(const NccPatches& p1, const std::vector<Keypoint>& k1,
                                            const NccPatches& p2, const std::vector<Keypoint>& k2, const NccOptions& options,
                                            const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& predict,
                                            const std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>& admissible);

std::vector<PutativeMatch> match_ncc(const cv::Mat& grey1, const std::vector<Keypoint>& k1, const cv::Mat& grey2,
                                     const std::vector<Keypoint>& k2, const NccOptions& options);

}  // namespace radmatch
